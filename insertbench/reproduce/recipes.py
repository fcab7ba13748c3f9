"""Training recipes: what ``insertbench reproduce`` needs to know about a method, as data
kept beside the method's policy, found through the entry-point group
``insertbench.recipes`` (each entry names a ``Recipe`` object; a package registers its own
in its pyproject.toml, and ``reproduce`` picks it up with no change of its own).

    [project.entry-points."insertbench.recipes"]
    posedp = "insertbench.policies.posedp_recipe:RECIPE"

A recipe says which policy to evaluate (the entry point in ``insertbench.policies``), the
demonstrations it learns from (observation mode, and its own count per task where it is not
the profile's), an optional once-per-run pre-stage whose output its training reads (RPDP's
encoder pretraining), the training command per task (an argument list with placeholders),
its training steps per profile, and which rows of the paper's tables the method reproduces.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib.metadata import entry_points

from insertbench.env import OBS_MODES
from insertbench.harness.paper import TABLES, paper_rows

RECIPE_GROUP = "insertbench.recipes"
# The placeholders a training command may use (Recipe.train_argv; {seed}: the training seed,
# which a run of several seeds needs); a pre-stage's command takes {steps} and {out}
# (PreStage.argv).
PLACEHOLDERS = ("{dataset}", "{task}", "{steps}", "{out}", "{pretrained}", "{seed}")


def steps_for(owner: str, steps: dict, profile: str) -> int:
    """``steps[profile]`` (ValueError naming ``owner`` where the profile has none)."""
    if profile not in steps:
        raise ValueError(f"{owner} has no training steps for profile {profile!r} (it has {', '.join(steps)})")
    return int(steps[profile])


@dataclass(frozen=True)
class DatasetSpec:
    """The demonstrations a method trains on: ``insertbench demos`` of each task in this
    observation mode, ``demos`` successful ones per task (None: the profile's count, 10 in
    both profiles; a number: the method's own, in every profile, e.g. ACT's 50). Methods
    whose specs give the same mode and count share one dataset per task."""

    obs_mode: str = "pose"
    demos: int | None = None

    def __post_init__(self):
        if self.obs_mode not in OBS_MODES:
            raise ValueError(f"DatasetSpec.obs_mode must be one of {OBS_MODES}, got {self.obs_mode!r}")
        if self.demos is not None and (isinstance(self.demos, bool) or not isinstance(self.demos, int)
                                       or self.demos < 1):
            raise ValueError(f"DatasetSpec.demos must be a whole number >= 1 or None, got {self.demos!r}")

    def to_dict(self) -> dict:
        return {"obs_mode": self.obs_mode, "demos": self.demos}


@dataclass(frozen=True)
class PreStage:
    """A command run once per reproduction before any training, whose output the trainings
    of every recipe naming it read through ``{pretrained}`` (RPDP's RGBD encoder, shared by
    ``rpdp`` and ``rpdp-cat``). Its output is ``DIR/pretrained/<name><output_suffix>``; it
    is finished when that file exists (the command must write it only when done), and a
    finished one is never rerun. Recipes share a pre-stage by naming an equal one."""

    name: str
    command: tuple[str, ...]  # the ``insertbench`` arguments, with {steps} and {out}
    steps: dict  # profile name -> steps ({steps})
    output_suffix: str = ".safetensors"
    description: str = ""

    def __post_init__(self):
        if not self.name or "/" in self.name or not self.command:
            raise ValueError(f"a pre-stage needs a name (no '/') and a command, got {self.name!r}")
        if "{out}" not in self.command or "{steps}" not in self.command:
            raise ValueError(f"pre-stage {self.name}: its command must take {{out}} and {{steps}}")

    def steps_for(self, profile: str) -> int:
        return steps_for(f"pre-stage {self.name}", self.steps, profile)

    def argv(self, *, steps: int, out: str) -> tuple[str, ...]:
        values = {"{steps}": str(steps), "{out}": out}
        return tuple(values.get(arg, arg) for arg in self.command)

    def to_dict(self) -> dict:
        return {"name": self.name, "command": list(self.command), "steps": dict(self.steps),
                "output_suffix": self.output_suffix}


@dataclass(frozen=True)
class Recipe:
    method: str  # the policy's entry-point name (insertbench.policies): the results file's policy id
    train: tuple[str, ...]  # the ``insertbench`` arguments that train one task, with PLACEHOLDERS
    steps: dict  # profile name -> training steps ({steps})
    checkpoint_suffix: str = ".safetensors"  # of {out}; the checkpoint a finished training leaves
    dataset: DatasetSpec | None = DatasetSpec()  # None: trains without demonstrations (RL)
    pretrain: PreStage | None = None  # run once before the trainings; its output is {pretrained}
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
        if (self.pretrain is not None) != ("{pretrained}" in self.train):
            raise ValueError(f"recipe {self.method}: a pre-stage and {{pretrained}} in its command go together")
        for table, row in self.paper_rows.items():
            if table not in TABLES or row not in paper_rows(table):
                raise ValueError(f"recipe {self.method}: the paper has no row {row!r} in table {table!r}")

    def steps_for(self, profile: str) -> int:
        return steps_for(f"recipe {self.method}", self.steps, profile)

    @property
    def takes_seed(self) -> bool:
        """Whether the training seed is a placeholder (else the command fixes its own)."""
        return "{seed}" in self.train

    def train_argv(self, *, task: str, dataset: str | None, steps: int, out: str,
                   pretrained: str | None = None, seed: int = 0) -> tuple[str, ...]:
        """The training command of one task, placeholders filled (``pretrained``: the output
        of the recipe's pre-stage; ``seed``: the training seed)."""
        if self.pretrain is not None and not pretrained:
            raise ValueError(f"recipe {self.method}: its training reads its pre-stage's output: pass pretrained")
        values = {"{task}": task, "{dataset}": dataset or "", "{steps}": str(steps), "{out}": out,
                  "{pretrained}": pretrained or "", "{seed}": str(seed)}
        return tuple(values.get(arg, arg) for arg in self.train)

    def to_dict(self) -> dict:
        return {"method": self.method, "train": list(self.train), "steps": dict(self.steps),
                "checkpoint_suffix": self.checkpoint_suffix,
                "dataset": None if self.dataset is None else self.dataset.to_dict(),
                "pretrain": None if self.pretrain is None else self.pretrain.to_dict(),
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
