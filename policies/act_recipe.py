"""ACT's training recipe for ``insertbench reproduce`` (entry point ``act`` in
``insertbench.recipes``): ``insertbench train act`` per task at the ``cpu`` size, the run's
training seed, one torch thread, 14 000 steps (``full``: the command's default, ACT's 2000 epochs at batch 8)
or 3500 (``quick``, a quarter, as PoseDP's 800 of 3000), on 50 demonstrations per task
recorded with ``--obs images`` (the front and wrist frames; the paper's 50 for its image and
point-cloud baselines, in both profiles). Torch-free."""

from insertbench.reproduce.recipes import DatasetSpec, Recipe

RECIPE = Recipe(
    method="act",
    train=("train", "act", "--dataset", "{dataset}", "--steps", "{steps}", "--out", "{out}", "--size", "cpu",
           "--seed", "{seed}", "--threads", "1", "--resume", "--quiet"),
    steps={"full": 14000, "quick": 3500},
    dataset=DatasetSpec(obs_mode="images", demos=50),
    paper_rows={"I": "ACT", "II": "ACT"},
    description="ACT: action chunking with a CVAE transformer from the front and wrist images (docs/policies.md)",
)
