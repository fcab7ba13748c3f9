"""The runner survives its policy (exceptions, NaN, wrong shapes, hangs, a dying process),
stops without a record when a worker is stopped from outside, and a run killed with
SIGKILL and resumed equals one that was never interrupted."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from insertbench.harness import results
from insertbench.harness.cli import format_table
from insertbench.harness.episode import TIMING_FIELDS
from insertbench.harness.pool import HarnessError
from insertbench.harness import runner
from insertbench.harness.runner import EvalConfig, evaluate
from insertbench.tasks import registered_ids

ROOT = Path(__file__).resolve().parents[2]
TASKS = tuple(registered_ids())  # Plug, MetalPart 0.28 / 0.08 / 0.03 / 0.01, USB-C
PLAN = {"Plug-v1": "raise", "MetalPart-0.28mm-v1": "nan", "MetalPart-0.08mm-v1": "hang",
        "MetalPart-0.03mm-v1": "shape", "MetalPart-0.01mm-v1": "exit", "USBC-v1": "ok"}


def test_bad_policies_fail_their_episodes_and_the_run_goes_on(tmp_path):
    out = tmp_path / "bad.json"
    doc = evaluate(EvalConfig(policy="harness_test_policies:misbehaving",
                              policy_kwargs={"plan": PLAN, "at_step": 3},
                              tasks=TASKS, splits=("id",), episodes=1, workers=2, step_timeout_s=1.0,
                              max_steps=6, out=str(out), progress=False))
    by_task = {}
    for e in doc["episodes"]:
        by_task.setdefault(e["env_id"].split("/")[1], []).append(e)
    assert sorted(by_task) == sorted(PLAN) and all(len(es) == 1 for es in by_task.values())  # nothing lost
    expected = {"raise": "act() raised RuntimeError: deliberate failure", "nan": "NaN or inf",
                "hang": "act() exceeded the step timeout of 1 s at step 2; the worker was killed",
                "shape": "shape (7,), expected (9,)",
                "exit": "worker process died (exit code 7) during act() at step 2"}
    for task, mode in PLAN.items():
        for e in by_task[task]:
            if mode == "ok":  # ran to the harness's step limit
                assert e["failure_class"] == "timeout" and e["steps"] == 6, e
            else:
                assert e["failure_class"] == "policy_error" and expected[mode] in e["failure_message"], e
                assert e["steps"] == 2 and not e["success"]
    assert json.loads(out.read_text()) == doc and not results.log_path(out).exists()
    (row,) = [r for r in doc["summary"] if r["env_id"] == "InsertBench/Plug-v1"]
    assert row["failures"] == {"policy_error": 1}


def test_workers_run_torch_on_one_thread():
    pytest.importorskip("torch")
    doc = evaluate(EvalConfig(policy="harness_test_policies:misbehaving",
                              policy_kwargs={"plan": {}, "check_torch": True},
                              tasks=TASKS[1:2], splits=("id",), episodes=1, workers=1, max_steps=3, progress=False))
    (e,) = doc["episodes"]
    assert e["failure_class"] == "timeout" and e["steps"] == 3, e  # NaN (policy_error) with more threads


def test_the_policys_training_record_and_seed_are_recorded():
    args = dict(policy="harness_test_policies:misbehaving", tasks=TASKS[1:2], splits=("id",), episodes=1, workers=1,
                max_steps=2, progress=False)
    training = {"seed": 2, "size": "cpu", "steps": 3000}
    doc = evaluate(EvalConfig(**args, policy_kwargs={"plan": {}, "training": training}))
    assert doc["policy"]["training"] == training
    assert "training seed 2" in format_table(doc).splitlines()[0]  # what `insertbench eval` prints
    assert evaluate(EvalConfig(**args, policy_kwargs={"plan": {}}))["policy"]["training"] is None


@pytest.mark.parametrize("crop_size", [None, 32])
def test_a_policy_declaring_images_gets_its_crops_and_the_goal(crop_size):
    try:
        doc = evaluate(EvalConfig(policy="harness_test_policies:image_checker", tasks=TASKS[1:2], splits=("id",),
                                  policy_kwargs={"crop_size": crop_size},
                                  episodes=1, workers=1, max_steps=2, progress=False))
    except HarnessError as exc:
        if "GL" in str(exc) or "gl" in str(exc):
            pytest.skip(f"offscreen rendering unavailable in the worker ({str(exc).splitlines()[-1]})")
        raise
    (e,) = doc["episodes"]
    assert doc["policy"]["obs_mode"] == "pose+rgbd"
    assert doc["policy"]["crop_size"] == crop_size  # the declared crop, recorded
    assert e["failure_class"] == "timeout" and e["steps"] == 2, e  # NaN (policy_error) if anything was missing


def test_a_policy_that_cannot_load_stops_the_run_with_its_error():
    with pytest.raises(HarnessError, match="(?s)failed to load.*no attribute"):
        evaluate(EvalConfig(policy="harness_test_policies:not_there", tasks=TASKS[:1], splits=("id",), episodes=1,
                            workers=1, progress=False))


def test_a_worker_stopped_from_outside_stops_the_run_without_recording_its_episode(tmp_path):
    # A SIGTERM (a user's kill, a session's end) is not the policy's failure: recorded as
    # policy_error it would be a wrong result that --resume keeps.
    out = tmp_path / "stopped.json"
    with pytest.raises(HarnessError, match=r"stopped from outside \(SIGTERM\); its episode is not recorded"):
        evaluate(EvalConfig(policy="harness_test_policies:misbehaving",
                            policy_kwargs={"plan": {"MetalPart-0.28mm-v1": "terminated"}, "at_step": 3},
                            tasks=TASKS[:2], splits=("id",), episodes=1, workers=1, max_steps=6, out=str(out),
                            progress=False))
    _, done = results.read_log(results.log_path(out))
    assert [(e["env_id"], e["failure_class"]) for e in done] == [("InsertBench/Plug-v1", "timeout")]
    assert not out.exists()


def _strip_timing(doc: dict) -> dict:
    doc = json.loads(json.dumps(doc))
    for key in ("created", "finished"):
        doc.pop(key)
    for e in doc["episodes"]:
        for key in TIMING_FIELDS:
            e.pop(key)
    return doc


def test_resume_after_sigkill_equals_an_uninterrupted_run(tmp_path):
    # A stochastic policy (the random walk, seeded from task_info) on two tasks.
    args = dict(policy="insertbench.harness.reference:random_walk", tasks=TASKS[1:3], splits=("id",), episodes=4,
                workers=2, max_steps=40)
    whole = evaluate(EvalConfig(**args, out=str(tmp_path / "whole.json"), progress=False))

    out = tmp_path / "killed.json"
    log = results.log_path(out)
    cmd = [sys.executable, "-m", "insertbench.cli", "eval", "--policy", args["policy"],
           "--tasks", ",".join(args["tasks"]), "--splits", "id", "--episodes", "4", "--workers", "2",
           "--max-steps", "40", "--out", str(out), "--quiet"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            env=dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(Path(__file__).parent)])))
    deadline = time.monotonic() + 120
    while not (log.exists() and log.read_text().count("\n") >= 3):  # header + 2 episodes
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < deadline, "the run never got going"
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)  # mid-run: the workers are on their next episodes
    proc.wait()
    proc.stderr.close()
    _, done = results.read_log(log)
    assert 2 <= len(done) < 8 and not out.exists()
    with open(log, "a") as f:
        f.write('{"env_id": "InsertBench/Metal')  # as if the kill had cut a line

    resumed = evaluate(EvalConfig(**args, out=str(out), resume=True, progress=False))
    assert _strip_timing(resumed) == _strip_timing(whole)
    assert json.loads(out.read_text()) == resumed and not log.exists()
    # Resuming a finished run changes nothing; a changed setting is refused.
    assert evaluate(EvalConfig(**args, out=str(out), resume=True, progress=False)) == resumed
    with pytest.raises(HarnessError, match="settings differ"):
        evaluate(EvalConfig(**dict(args, episodes=5), out=str(out), resume=True, progress=False))


def test_resume_with_nothing_written_starts_the_run(tmp_path, capsys):
    args = dict(policy="insertbench.harness.reference:random_walk", tasks=TASKS[:1], splits=("id",), episodes=1,
                workers=1, max_steps=5, progress=False)
    out = tmp_path / "fresh.json"
    doc = evaluate(EvalConfig(**args, out=str(out), resume=True))
    assert "nothing to resume" in capsys.readouterr().err
    assert json.loads(out.read_text()) == doc and len(doc["episodes"]) == 1
    assert _strip_timing(doc) == _strip_timing(evaluate(EvalConfig(**args)))


def test_existing_results_are_never_overwritten(tmp_path):
    out = tmp_path / "r.json"
    out.write_text("{}")
    with pytest.raises(HarnessError, match="exists"):
        evaluate(EvalConfig(tasks=TASKS[:1], splits=("id",), episodes=1, out=str(out), progress=False))


def test_a_policy_raising_systemexit_or_keyboardinterrupt_fails_its_episode_with_what_it_raised():
    plan = {"Plug-v1": "sys_exit", "MetalPart-0.28mm-v1": "interrupt"}
    doc = evaluate(EvalConfig(policy="harness_test_policies:misbehaving", policy_kwargs={"plan": plan, "at_step": 2},
                              tasks=TASKS[:3], splits=("id",), episodes=1, workers=1, max_steps=4, progress=False))
    by_task = {e["env_id"].split("/")[1]: e for e in doc["episodes"]}
    for task, raised in (("Plug-v1", "SystemExit"), ("MetalPart-0.28mm-v1", "KeyboardInterrupt")):
        e = by_task[task]
        assert e["failure_class"] == "policy_error" and e["steps"] == 1, e
        assert e["failure_message"].startswith(f"act() raised {raised}"), e
        assert "must not end the worker process" in e["failure_message"], e
    assert by_task["MetalPart-0.08mm-v1"]["failure_class"] == "timeout"  # the same worker went on


def _unbatched_view(doc: dict) -> dict:
    """The document without timings, the batch size, the physics threads and the fallback notes."""
    doc = _strip_timing(doc)
    doc["settings"].pop("batch_size")
    doc["settings"].pop("physics_threads")
    for e in doc["episodes"]:
        e.pop("batch_fallback")
    return doc


@pytest.mark.parametrize("fail,message", [
    ("raise", "act_batch() raised RuntimeError: deliberate batch failure"),
    ("hang", "act_batch() exceeded the step timeout of 1 s at step 2; the worker was killed")])
def test_a_failing_batch_costs_no_episode_and_is_rerun_unbatched(fail, message):
    # Two tasks x 3 episodes in batches of 2: batches of 2 and 1 per task; only batches of
    # more than one fail (on their third call), so the rerun unbatched episodes go through.
    args = dict(policy="harness_test_policies:batched_jitter", tasks=TASKS[1:3], splits=("id",), episodes=3,
                workers=2, step_timeout_s=1.0, max_steps=6, progress=False)
    batched = evaluate(EvalConfig(**args, batch_size=2, policy_kwargs={"fail": fail, "fail_at": 3}))
    unbatched = evaluate(EvalConfig(**args, policy_kwargs={"fail": fail, "fail_at": 3}))
    assert batched["settings"]["batch_size"] == 2 and unbatched["settings"]["batch_size"] == 1
    fallbacks = [e["batch_fallback"] for e in batched["episodes"]]
    assert all(message in f and f.endswith("rerun unbatched") for f in fallbacks[0:2] + fallbacks[3:5]), fallbacks
    assert fallbacks[2] is None and fallbacks[5] is None  # the batches of one
    assert all(e["failure_class"] == "timeout" and e["steps"] == 6 for e in batched["episodes"])
    assert _unbatched_view(batched) == _unbatched_view(unbatched)


def test_a_batch_gives_each_episode_what_it_gets_alone_whatever_its_physics_threads():
    args = dict(policy="harness_test_policies:batched_jitter", policy_kwargs={"end_after": 3}, tasks=TASKS[1:2],
                splits=("id", "ood"), episodes=3, workers=1, max_steps=5, progress=False)
    unbatched = evaluate(EvalConfig(**args))
    serial, threaded = (evaluate(EvalConfig(**args, batch_size=3, physics_threads=n)) for n in (1, 3))
    assert [doc["settings"]["physics_threads"] for doc in (unbatched, serial, threaded)] == [1, 1, 3]
    assert all(e["batch_fallback"] is None for e in serial["episodes"] + threaded["episodes"])
    assert len({e["steps"] for e in threaded["episodes"]}) > 1  # members of a batch ended at different steps
    assert _unbatched_view(threaded) == _unbatched_view(serial) == _unbatched_view(unbatched)


def test_the_default_physics_threads_share_the_cpus_among_the_workers(monkeypatch):
    monkeypatch.setattr(runner, "available_cpus", lambda: 4)
    assert [runner.default_physics_threads(w, 8) for w in (1, 2, 3, 4, 8)] == [4, 2, 1, 1, 1]
    assert runner.default_physics_threads(1, 2) == 2  # no more threads than episodes in a batch


def test_a_batch_size_for_a_policy_without_the_batched_protocol_is_refused():
    with pytest.raises(HarnessError, match="does not implement the batched protocol"):
        evaluate(EvalConfig(policy="insertbench.harness.reference:random_walk", tasks=TASKS[:1], splits=("id",),
                            episodes=2, workers=1, batch_size=2, max_steps=2, progress=False))
