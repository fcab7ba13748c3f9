"""The SPOT-style baseline's training recipe for ``insertbench reproduce`` (entry point
``spot`` in ``insertbench.recipes``): PoseDP's, with the MLP pose encoder. It fills the
paper's SPOT rows (Tables I, II) and "PoseDP w/ MLP" (the ablation, Tables III, IV): the
paper reports them separately, this benchmark's baseline is one model. Torch-free."""

from insertbench.reproduce.recipes import DatasetSpec, Recipe

RECIPE = Recipe(
    method="spot",
    train=("train", "spot", "--dataset", "{dataset}", "--steps", "{steps}", "--out", "{out}",
           "--size", "cpu", "--seed", "0", "--threads", "1", "--resume", "--quiet"),
    steps={"full": 3000, "quick": 1000},
    dataset=DatasetSpec(obs_mode="pose"),
    paper_rows={"I": "SPOT", "II": "SPOT", "III": "PoseDP w/ MLP", "IV": "PoseDP w/ MLP"},
    description="SPOT-style: PoseDP's backbone with an MLP pose encoder (docs/policies.md)",
)
