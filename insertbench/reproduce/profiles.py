"""Reproduction profiles: how much of the paper's protocol ``insertbench reproduce`` runs.

- ``full``: the protocol of the leaderboard (docs/protocol.md): all six tasks, 10
  demonstrations per task (a recipe with its own count keeps it: ACT's and the RISE-like's
  50), each recipe's full training, 100 episodes per task and split (``id`` and ``ood``) on
  the public seeds; every registered recipe unless ``--methods`` says otherwise.
- ``quick``: three tasks spanning the clearances (Plug, MetalPart 0.08 mm, USB-C), the same
  demonstrations as ``full`` (the 50 of ACT and the RISE-like too: the paper gives them five
  times the pose methods' demonstrations, and recording them costs far less than their
  training), each recipe's ``quick`` training (fewer steps: its numbers are biased low, not
  only less certain), 12 episodes per cell (a Wilson 95 % interval about ±25 points wide at
  50 %), sized to finish within 45 minutes on 2 cores for its default methods, PoseDP
  and SPOT-style (docs/reproduce.md, "Cost"); the others run through ``--methods``. Its
  tables say so.

Both train each method once per task, with training seed 0. ``seeds`` trains and evaluates
it once per training seed instead (``--seeds 0,1,2``: three checkpoints per task, three
results files, pooled per cell in the tables and the leaderboard's row).

A profile can be changed field by field (``dataclasses.replace``; the command's
``--tasks``, ``--demos``, ``--steps``, ``--episodes``, ``--max-steps``, ``--seeds``); the run's
``reproduce.json`` records the profile it ran, and a changed one is marked custom.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from insertbench.tasks import SPLITS, registered_ids


@dataclass(frozen=True)
class Profile:
    name: str  # the recipes' steps are looked up by this name (Recipe.steps)
    tasks: tuple[str, ...]
    demos: int  # successful demonstrations per task, for a recipe without its own count (DatasetSpec.demos)
    episodes: int  # per task and split
    splits: tuple[str, ...] = ("id", "ood")
    steps: int | None = None  # training (and pre-stage) steps for every method; None: each recipe's for ``name``
    max_steps: int | None = None  # cut every episode (smoke runs; the leaderboard rejects such files)
    methods: tuple[str, ...] = ()  # the methods run without --methods; (): every registered recipe
    seeds: tuple[int, ...] = (0,)  # training seeds: each method trained and evaluated once per seed
    recipe_demos: bool = True  # a recipe's own count applies; False (--demos): ``demos`` for every method
    custom: bool = False  # changed from the named profile
    note: str = ""

    def __post_init__(self):
        known = registered_ids()
        bad = [t for t in self.tasks if t not in known]
        if bad or not self.tasks or len(set(self.tasks)) != len(self.tasks):
            raise ValueError(f"profile {self.name}: tasks must be distinct registered ids, got {self.tasks}")
        if self.demos < 1 or self.episodes < 1:
            raise ValueError(f"profile {self.name}: demos and episodes must be >= 1")
        if not self.splits or any(s not in SPLITS for s in self.splits):
            raise ValueError(f"profile {self.name}: splits must be a subset of {SPLITS}")
        if self.steps is not None and self.steps < 1 or self.max_steps is not None and self.max_steps < 1:
            raise ValueError(f"profile {self.name}: steps and max_steps must be >= 1 or None")
        if (not self.seeds or len(set(self.seeds)) != len(self.seeds)
                or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in self.seeds)):
            raise ValueError(f"profile {self.name}: seeds must be distinct whole numbers >= 0, got {self.seeds}")

    def demos_for(self, dataset) -> int:
        """Demonstrations per task of a recipe's ``DatasetSpec``."""
        return dataset.demos if self.recipe_demos and dataset.demos is not None else self.demos

    def to_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


def unit_name(method: str, seed: int, seeds) -> str:
    """The name of one method's training ``seed`` in a run of the training ``seeds``:
    ``method``, or ``method-seed<k>`` with several (its results file's stem, its progress label)."""
    return method if len(seeds) == 1 else f"{method}-seed{seed}"


QUICK_TASKS = ("InsertBench/Plug-v1", "InsertBench/MetalPart-0.08mm-v1", "InsertBench/USBC-v1")

PROFILES = {
    "full": Profile("full", tuple(registered_ids()), demos=10, episodes=100,
                    note="the paper's protocol as the leaderboard uses it"),
    "quick": Profile("quick", QUICK_TASKS, demos=10, episodes=12, methods=("posedp", "spot"),
                     note="a reduced protocol: 3 tasks, 12 episodes per cell (intervals about ±25 points wide), "
                          "and fewer training steps, which bias the success rates low"),
}
