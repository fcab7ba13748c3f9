"""PoseDP's training recipe for ``insertbench reproduce`` (entry point ``posedp`` in
``insertbench.recipes``): 3000 steps (``full``, as the leaderboard's checkpoints) or 800
(``quick``) of ``insertbench train posedp`` per task at the ``cpu`` size, the run's training
seed, one torch thread, on the task's demonstrations. Kept free of torch so that listing recipes is cheap."""

from insertbench.reproduce.recipes import DatasetSpec, Recipe

RECIPE = Recipe(
    method="posedp",
    train=("train", "posedp", "--dataset", "{dataset}", "--steps", "{steps}", "--out", "{out}",
           "--size", "cpu", "--seed", "{seed}", "--threads", "1", "--resume", "--quiet"),
    steps={"full": 3000, "quick": 800},
    dataset=DatasetSpec(obs_mode="pose"),
    paper_rows={"I": "PoseDP", "II": "PoseDP", "III": "PoseDP w/ DPE", "IV": "PoseDP w/ DPE"},
    description="PoseDP: pose diffusion policy with the disentangled pose encoder (docs/policies.md)",
)
