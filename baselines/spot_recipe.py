"""The SPOT-style baseline's training recipe for ``insertbench reproduce`` (entry point
``spot`` in ``insertbench.recipes``): PoseDP's (policies/posedp_recipe.py) with ``insertbench
train spot``, the MLP pose encoder. It fills the paper's SPOT rows (Tables I, II) and
"PoseDP w/ MLP" (the ablation, Tables III, IV): the paper reports them separately, this
benchmark's baseline is one model. Torch-free."""

import dataclasses

from insertbench.policies.posedp_recipe import RECIPE as POSEDP

RECIPE = dataclasses.replace(
    POSEDP,
    method="spot",
    train=tuple("spot" if arg == "posedp" else arg for arg in POSEDP.train),
    paper_rows={"I": "SPOT", "II": "SPOT", "III": "PoseDP w/ MLP", "IV": "PoseDP w/ MLP"},
    description="SPOT-style: PoseDP's backbone with an MLP pose encoder (docs/policies.md)",
)
