"""Training recipes: what ``insertbench reproduce`` needs to know about a method, as data
kept beside the method's policy, found through the entry-point group
``insertbench.recipes`` (each entry names a ``Recipe`` object; a package registers its own
in its pyproject.toml, and ``reproduce`` picks it up with no change of its own).

    [project.entry-points."insertbench.recipes"]
    posedp = "insertbench.policies.posedp_recipe:RECIPE"

A recipe says which policy to evaluate (the entry point in ``insertbench.policies``), the
demonstrations it learns from, the training command per task (an argument list with
placeholders), its training steps per profile, and which rows of the paper's tables the
method reproduces.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib.metadata import entry_points

from insertbench.harness.paper import TABLES, paper_rows

RECIPE_GROUP = "insertbench.recipes"
# The placeholders a training command may use (Recipe.train_argv).
PLACEHOLDERS = ("{dataset}", "{task}", "{steps}", "{out}")


@dataclass(frozen=True)
class DatasetSpec:
    """The demonstrations a method trains on: ``insertbench demos`` of each task, with this
    observation mode (the profile sets how many). Methods with equal specs share them."""

    obs_mode: str = "pose"


@dataclass(frozen=True)
class Recipe:
    method: str  # the policy's entry-point name (insertbench.policies): the results file's policy id
    train: tuple[str, ...]  # the ``insertbench`` arguments that train one task, with PLACEHOLDERS
    steps: dict  # profile name -> training steps ({steps})
    checkpoint_suffix: str = ".safetensors"  # of {out}; the checkpoint a finished training leaves
    dataset: DatasetSpec | None = DatasetSpec()  # None: trains without demonstrations (RL)
    paper_rows: dict = field(default_factory=dict)  # table ("I".."IV") -> the paper's row it reproduces
    policy_kwargs: dict = field(default_factory=dict)  # for the evaluation's factory
    description: str = ""

    def __post_init__(self):
        if not self.method or not self.train:
            raise ValueError("a recipe needs a method and a training command")
        if "{out}" not in self.train or "{steps}" not in self.train:
            raise ValueError(f"recipe {self.method}: its training command must take {{out}} and {{steps}}")
        if self.dataset is not None and "{dataset}" not in self.train:
            raise ValueError(f"recipe {self.method}: it has a dataset, so its command must take {{dataset}}")
        for table, row in self.paper_rows.items():
            if table not in TABLES or row not in paper_rows(table):
                raise ValueError(f"recipe {self.method}: the paper has no row {row!r} in table {table!r}")

    def steps_for(self, profile: str) -> int:
        if profile not in self.steps:
            raise ValueError(f"recipe {self.method} has no training steps for profile {profile!r} "
                             f"(it has {', '.join(self.steps)})")
        return int(self.steps[profile])

    def train_argv(self, *, task: str, dataset: str | None, steps: int, out: str) -> tuple[str, ...]:
        """The training command of one task, placeholders filled."""
        values = {"{task}": task, "{dataset}": dataset or "", "{steps}": str(steps), "{out}": out}
        return tuple(values.get(arg, arg) for arg in self.train)

    def to_dict(self) -> dict:
        return {"method": self.method, "train": list(self.train), "steps": dict(self.steps),
                "checkpoint_suffix": self.checkpoint_suffix,
                "dataset": None if self.dataset is None else {"obs_mode": self.dataset.obs_mode},
                "paper_rows": dict(self.paper_rows), "policy_kwargs": dict(self.policy_kwargs)}


def load_recipes() -> dict[str, Recipe]:
    """Every registered recipe, by method (ValueError for a method registered twice or an
    entry that is not a Recipe)."""
    out: dict[str, Recipe] = {}
    for ep in entry_points(group=RECIPE_GROUP):
        recipe = ep.load()
        if not isinstance(recipe, Recipe):
            raise ValueError(f"entry point {ep.name} = {ep.value} in {RECIPE_GROUP} is not a Recipe")
        if recipe.method in out:
            raise ValueError(f"two recipes for the method {recipe.method!r} (one is {ep.value})")
        out[recipe.method] = recipe
    return dict(sorted(out.items()))
