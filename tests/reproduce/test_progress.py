"""The progress display: done / total per stage, and a time left that starts from the unit
costs (weighed by the tasks' physics) and follows how fast the finished units went."""

import io

import pytest

from insertbench.reproduce import progress as progress_module
from insertbench.reproduce.progress import MEASURED_SUBSTEPS, UNIT_COST_S, Progress, physics_weight


@pytest.fixture
def clock(monkeypatch):
    now = [1000.0]
    monkeypatch.setattr(progress_module.time, "monotonic", lambda: now[0])
    return now


def test_the_estimate_follows_the_measured_speed(clock):
    out = io.StringIO()
    p = Progress(stream=out)
    p.plan("train", items=4, units=4000, parallel=2)  # four trainings of 1000 steps, two at a time
    p.plan("eval", items=1, units=100, parallel=2)
    planned = UNIT_COST_S["train"] * 4000 / 2 + UNIT_COST_S["eval"] * 100 / 2
    assert p.left_s() == pytest.approx(planned)
    p.start("train")
    clock[0] += 2 * UNIT_COST_S["train"] * 2000 / 2  # the first 2000 steps took twice the estimate
    p.done("train", "a", 1000)
    p.done("train", "b", 1000)
    assert p.speed() == pytest.approx(2.0)
    assert p.left_s("train") == pytest.approx(2 * UNIT_COST_S["train"] * 2000 / 2)
    assert p.left_s() == pytest.approx(2 * (UNIT_COST_S["train"] * 2000 + UNIT_COST_S["eval"] * 100) / 2)
    assert out.getvalue().splitlines()[-1].startswith("[2/4 train 2/4] b done")


def test_units_found_done_are_not_counted_as_work_left(clock):
    p = Progress(stream=io.StringIO())
    p.plan("demos", items=3, units=30, parallel=1)
    p.skip("demos", "Plug", 10)
    assert p.left_s("demos") == pytest.approx(UNIT_COST_S["demos"] * 20)
    assert p.speed() == 1.0  # nothing measured yet: the unit costs as they are


def test_a_tasks_units_weigh_as_its_physics_substeps():
    # MetalPart 0.03 and 0.01 mm step 4 times as finely as 0.08 mm (docs/physics.md), so a
    # demonstration there is estimated at 4 of those measured on 0.08 mm; training is not physics.
    assert physics_weight("demos", "InsertBench/MetalPart-0.08mm-v1") == 1.0
    assert physics_weight("demos", "InsertBench/MetalPart-0.01mm-v1") == pytest.approx(1067 / 267)
    assert physics_weight("eval", "InsertBench/MetalPart-0.03mm-v1") == pytest.approx(1067 / MEASURED_SUBSTEPS["eval"])
    assert physics_weight("train", "InsertBench/MetalPart-0.01mm-v1") == 1.0
