"""The progress display of ``insertbench reproduce``: one line per event (a stage starts, a
unit of work ends) with what runs, done / total, and the estimated time left, for the
stage and for the whole run.

The estimate starts from measured costs per unit of work (``UNIT_COST_S``, CPU-seconds on
the 2-core development machine) divided by the parallel workers, and follows the run:
once units of a stage have finished, the rest of the stage, and the stages after it, are
scaled by how fast the finished units went against their estimate.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field

# CPU-seconds per unit of work on tasks v1, measured here with /usr/bin/time (docs/reproduce.md,
# "Cost"): a demonstration attempt of the human-like expert (MetalPart 0.08 mm: 24 CPU-s for
# 3 attempts, start-up included), a training step of the cpu-size U-Net at batch 80 on one
# thread (0.27 s; 11 s of start-up per training, spread over its steps here), and an
# evaluation episode of PoseDP / SPOT-style (22-23 s on average over the quick profile's
# three tasks, from the episodes' wall_s in a quiet run with 2 workers), and a step of
# RPDP's encoder pretraining at batch 32 on one thread (60 steps 49.6 CPU-s against 10 steps
# 21.4; the rendering of its pairs, some 16 s for 16 pairs with start-up, is not counted).
# Other policies' training steps cost more (RPDP about 7 times PoseDP's): the estimate
# rescales itself once the first trainings end.
UNIT_COST_S = {"demos": 8.0, "pretrain": 0.57, "train": 0.28, "eval": 23.0}
# A demonstration attempt's and an episode's cost grows with the task's physics substeps per
# control step (MetalPart 0.03 and 0.01 mm: 1067); the units above were measured on tasks
# of these many (demonstrations: MetalPart 0.08 mm; episodes: the quick profile's Plug 134,
# MetalPart 0.08 mm and USB-C 267). Measured with pose-servo, a simulated second cost 4.9
# times as much on MetalPart 0.03 mm as on 0.08 mm, for 4 times the substeps.
MEASURED_SUBSTEPS = {"demos": 267.0, "eval": (134 + 267 + 267) / 3}
STAGES = ("demos", "pretrain", "train", "eval", "tables")
# A run's stages: "pretrain" only where a recipe has a pre-stage (Recipe.pretrain).
WITHOUT_PRETRAIN = tuple(s for s in STAGES if s != "pretrain")


def physics_weight(stage: str, env_id: str) -> float:
    """How many of ``stage``'s measured units (``UNIT_COST_S``) one unit on ``env_id`` costs:
    its physics substeps per control step against those the unit was measured on (1 for
    the stages whose cost is not the simulation's)."""
    if stage not in MEASURED_SUBSTEPS:
        return 1.0
    from insertbench.sim.physics import PhysicsSettings
    from insertbench.tasks import make_spec, registered_ids

    kwargs = registered_ids()[env_id]
    return PhysicsSettings.for_task(make_spec(**kwargs)).n_substeps / MEASURED_SUBSTEPS[stage]


@dataclass
class _Stage:
    name: str
    total_units: float = 0.0  # in cost units (attempts, steps, episodes)
    done_units: float = 0.0
    parallel: int = 1
    started: float | None = None
    elapsed: float = 0.0
    items_total: int = 0
    items_done: int = 0

    def estimate_s(self, units: float) -> float:
        return units * UNIT_COST_S.get(self.name, 0.0) / self.parallel


@dataclass
class Progress:
    enabled: bool = True
    stream: object = field(default_factory=lambda: sys.stderr)
    names: tuple[str, ...] = WITHOUT_PRETRAIN  # this run's stages, in STAGES' order
    stages: dict = field(init=False)

    def __post_init__(self):
        if not set(self.names) <= set(STAGES):
            raise ValueError(f"stages must be among {STAGES}, got {self.names}")
        self.stages = {name: _Stage(name) for name in self.names}

    def plan(self, stage: str, items: int, units: float, parallel: int) -> None:
        s = self.stages[stage]
        s.items_total, s.total_units, s.parallel = items, units, max(1, parallel)

    def start(self, stage: str, running: str = "") -> None:
        s = self.stages[stage]
        s.started = time.monotonic()
        self._say(stage, f"start{': ' + running if running else ''}")

    def done(self, stage: str, item: str, units: float, seconds: float | None = None) -> None:
        s = self.stages[stage]
        s.items_done += 1
        s.done_units += units
        s.elapsed = time.monotonic() - (s.started or time.monotonic())
        took = f" in {_fmt(seconds)}" if seconds is not None else ""
        self._say(stage, f"{item} done{took}")

    def skip(self, stage: str, item: str, units: float) -> None:
        """A unit found finished by an earlier run (never redone)."""
        s = self.stages[stage]
        s.items_done += 1
        s.items_total = max(s.items_total, s.items_done)
        s.total_units -= units
        s.total_units = max(s.total_units, s.done_units)
        self._say(stage, f"{item} already done: kept")

    def finish(self, stage: str) -> None:
        s = self.stages[stage]
        s.elapsed = time.monotonic() - (s.started or time.monotonic())
        self._say(stage, f"finished in {_fmt(s.elapsed)}")

    def speed(self) -> float:
        """Measured / estimated time of the work finished so far (1 before any)."""
        est = sum(s.estimate_s(s.done_units) for s in self.stages.values())
        took = sum(s.elapsed for s in self.stages.values() if s.done_units)
        return took / est if est > 0 and took > 0 else 1.0

    def left_s(self, stage: str | None = None) -> float:
        ratio = self.speed()
        names = [stage] if stage else list(self.names)
        return sum(ratio * s.estimate_s(max(0.0, s.total_units - s.done_units))
                   for s in (self.stages[n] for n in names))

    def _say(self, stage: str, what: str) -> None:
        if not self.enabled:
            return
        s = self.stages[stage]
        n = self.names.index(stage) + 1
        counts = f" {s.items_done}/{s.items_total}" if s.items_total else ""
        print(f"[{n}/{len(self.names)} {stage}{counts}] {what} · left: stage ~{_fmt(self.left_s(stage))}, "
              f"all ~{_fmt(self.left_s())}", file=self.stream, flush=True)


def _fmt(seconds: float) -> str:
    seconds = max(0.0, seconds)
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"
