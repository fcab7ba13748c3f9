"""The RISE-like baseline's training recipe for ``insertbench reproduce`` (entry point
``rise`` in ``insertbench.recipes``): ``insertbench train rise`` per task with PoseDP's
schedule (3000 steps ``full``, 800 ``quick``; ``cpu`` size, the run's training seed, one torch thread), on 50
demonstrations per task recorded with ``--obs pose+pointcloud`` (the front camera's cloud;
the paper's 50 for its image and point-cloud baselines, in both profiles). Torch-free."""

import dataclasses

from insertbench.policies.posedp_recipe import RECIPE as POSEDP
from insertbench.reproduce.recipes import DatasetSpec

RECIPE = dataclasses.replace(
    POSEDP,
    method="rise",
    train=tuple("rise" if arg == "posedp" else arg for arg in POSEDP.train),
    dataset=DatasetSpec(obs_mode="pose+pointcloud", demos=50),
    paper_rows={"I": "RISE", "II": "RISE"},
    description="RISE-like: a diffusion policy over the front camera's point cloud (docs/policies.md)",
)
