"""The Ray backend on a local 2-CPU Ray instance started by the test: the same records as
the local pool for the same seeds, and the local pool's isolation (hangs, crashes, errors
cost only their episode)."""

import pytest

from insertbench.harness.episode import TIMING_FIELDS
from insertbench.harness.runner import EvalConfig, evaluate

ray = pytest.importorskip("ray")

TASKS = ("InsertBench/Plug-v1", "InsertBench/MetalPart-0.28mm-v1")  # the cheapest physics: CI's time


@pytest.fixture(scope="module")
def ray_backend():
    from insertbench.harness.ray_backend import RayBackend

    backend = RayBackend(workers=2)
    yield backend
    backend.close()


def _untimed(doc):
    return [{k: v for k, v in e.items() if k not in TIMING_FIELDS} for e in doc["episodes"]]


def test_ray_equals_local_on_four_episodes(ray_backend):
    config = EvalConfig(policy="scripted", tasks=TASKS, splits=("id",), episodes=2, workers=2, max_steps=150,
                        progress=False)
    local = evaluate(config)
    on_ray = evaluate(config, backend=ray_backend)
    assert len(local["episodes"]) == 4
    assert _untimed(on_ray) == _untimed(local)  # bit for bit: every depth, penetration and flag
    assert on_ray["summary"] == local["summary"]
    assert len({e["final_depth_mm"] for e in local["episodes"]}) == 4  # four different episodes compared


def test_ray_isolates_a_hang_a_crash_and_an_exception(ray_backend):
    plan = {"Plug-v1": "hang", "MetalPart-0.28mm-v1": "exit", "MetalPart-0.08mm-v1": "raise", "USBC-v1": "ok"}
    tasks = tuple(f"InsertBench/{t}" for t in plan)
    doc = evaluate(EvalConfig(policy="harness_test_policies:misbehaving", policy_kwargs={"plan": plan, "at_step": 3},
                              tasks=tasks, splits=("id",), episodes=1, workers=2, step_timeout_s=2.0, max_steps=6,
                              progress=False), backend=ray_backend)
    by_task = {e["env_id"].split("/")[1]: e for e in doc["episodes"]}
    assert sorted(by_task) == sorted(plan)  # no episode lost
    assert "act() exceeded the step timeout of 2 s at step 2; the actor was killed" in by_task["Plug-v1"]["failure_message"]
    assert "the Ray actor died" in by_task["MetalPart-0.28mm-v1"]["failure_message"]
    assert "act() raised RuntimeError: deliberate failure" in by_task["MetalPart-0.08mm-v1"]["failure_message"]
    for task in ("Plug-v1", "MetalPart-0.28mm-v1", "MetalPart-0.08mm-v1"):
        assert by_task[task]["failure_class"] == "policy_error" and not by_task[task]["success"]
    assert by_task["Plug-v1"]["steps"] == by_task["MetalPart-0.08mm-v1"]["steps"] == 2
    assert by_task["MetalPart-0.28mm-v1"]["steps"] <= 2  # the progress last polled before the crash
    assert by_task["USBC-v1"]["failure_class"] == "timeout" and by_task["USBC-v1"]["steps"] == 6


def test_ray_runs_commands_as_tasks_with_their_environment(ray_backend):
    from insertbench.harness.backends import Command

    probe = "import os, sys; print(os.environ['PROBE']); sys.exit({})"
    commands = [Command(f"c{i}", ("-c", probe.format(i)), env={"PROBE": f"value-{i}"}) for i in range(2)]
    done = {}
    ray_backend.run_commands(commands, lambda cmd, result: done.setdefault(cmd.label, result))
    assert done["c0"].returncode == 0 and done["c0"].output_tail.strip() == "value-0"
    assert done["c1"].returncode == 1 and done["c1"].output_tail.strip() == "value-1"
