"""RPDP's and RPDP w/ Cat's training recipes for ``insertbench reproduce`` (entry points
``rpdp`` and ``rpdp-cat`` in ``insertbench.recipes``). Both first need the goal-conditioned
RGBD encoder pretrained in simulation (``insertbench pretrain rgbd-encoder``, docs/policies.md,
"Pretraining"): one pre-stage, run once per reproduction and shared by the two, 2000 steps
(``full``, the command's default) or 500 (``quick``, a quarter as PoseDP's training) on
USB-C and MetalPart 0.08 mm (the command's default tasks). Then per task PoseDP's schedule
(3000 or 800 steps, ``cpu`` size, the run's training seed, one torch thread; the pre-stage
at seed 0 for every training seed) of ``insertbench train
rpdp|rpdp-cat`` from that encoder, on ``pose+rgbd`` demonstrations: the 96 px crops of the
``cpu`` size (``insertbench demos``' default) with each demonstration's seated last frame as
its goal crop; the profile's 10 per task, as the paper's pose methods. Torch-free."""

import dataclasses

from insertbench.reproduce.recipes import DatasetSpec, PreStage, Recipe

RGBD_ENCODER = PreStage(
    name="rgbd-encoder",
    command=("pretrain", "rgbd-encoder", "--tasks", "USBC-v1,MetalPart-0.08mm-v1", "--steps", "{steps}",
             "--size", "cpu", "--seed", "0", "--threads", "1", "--out", "{out}", "--quiet"),
    steps={"full": 2000, "quick": 500},
    description="RPDP's goal-conditioned RGBD encoder, pretrained on rendered (current, goal) pairs",
)

RECIPE = Recipe(
    method="rpdp",
    train=("train", "rpdp", "--dataset", "{dataset}", "--steps", "{steps}", "--out", "{out}", "--size", "cpu",
           "--seed", "{seed}", "--threads", "1", "--pretrained", "{pretrained}", "--resume", "--quiet"),
    steps={"full": 3000, "quick": 800},
    dataset=DatasetSpec(obs_mode="pose+rgbd"),
    pretrain=RGBD_ENCODER,
    paper_rows={"I": "RPDP", "II": "RPDP", "III": "RPDP w/ PRGF", "IV": "RPDP w/ PRGF"},
    description="RPDP: pose and goal-conditioned RGBD features fused by the PRGF gate (docs/policies.md)",
)

CAT_RECIPE = dataclasses.replace(
    RECIPE,
    method="rpdp-cat",
    train=tuple("rpdp-cat" if arg == "rpdp" else arg for arg in RECIPE.train),
    paper_rows={"III": "RPDP w/ Cat", "IV": "RPDP w/ Cat"},
    description="RPDP w/ Cat: RPDP with the two features concatenated instead of gated (the ablation)",
)
