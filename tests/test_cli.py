"""The insertbench command: task names, errors for bad input, and a real evaluation."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from insertbench.cli import main
from insertbench.harness import results
from insertbench.harness.seeds import episode_seeds


@pytest.mark.parametrize("argv,message", [
    (["eval", "--tasks", "Bogus-v0"], "unknown task"), (["eval", "--splits", "test"], "splits"),
    (["eval", "--policy", "nope"], "unknown policy 'nope'"), (["eval", "--episodes", "0"], "episodes must be >= 1"),
    (["eval", "--resume"], "resume needs"), (["eval", "--policy-kwargs", "[1]"], "JSON object"),
    (["eval", "--seeds", "salted"], "INSERTBENCH_SEED_SALT"),
    (["eval", "--address", "head:6379"], "it needs backend 'ray'"),
    (["eval", "--status"], "--status needs --out"), (["eval", "--status", "--out", "/nonexistent/r.json"], "no run at"),
    (["reproduce", "--methods", "nope"], "no training recipe for nope"),
    (["reproduce", "--episodes", "0"], "demos and episodes must be >= 1"),
])
def test_bad_arguments_exit_with_a_message(argv, message, monkeypatch):
    monkeypatch.delenv("INSERTBENCH_SEED_SALT", raising=False)
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert message in str(exc.value.code)


def test_eval_prints_a_table_and_writes_the_results(tmp_path, capsys):
    out = tmp_path / "results.json"
    argv = ["eval", "--tasks", "MetalPart-0.28mm-v1", "--splits", "id", "--episodes", "1", "--workers", "1",
            "--quiet", "--out", str(out)]
    assert main(argv) == 0
    table = capsys.readouterr().out
    assert "policy scripted (privileged, public seeds)" in table
    assert "InsertBench/MetalPart-0.28mm-v1" in table and "1/1" in table
    doc = json.loads(out.read_text())
    (episode,) = doc["episodes"]
    assert episode["success"] is True and episode["seed"] == episode_seeds("id", 0).env_seed
    assert doc["policy"]["id"] == "scripted" and doc["policy"]["privileged"] is True
    assert doc["summary"][0]["successes"] == 1
    with pytest.raises(SystemExit, match="exists"):  # never overwritten
        main(argv)

    # --status: the finished file's table; then a run still going on, read from its log
    # without touching it (its last line half written).
    assert main(["eval", "--status", "--out", str(out)]) == 0
    status = capsys.readouterr().out
    assert "complete, 1 episodes" in status and "1/1" in status
    header = {k: v for k, v in doc.items() if k not in ("episodes", "summary")}
    header["settings"] = dict(header["settings"], episodes=3, tasks=[episode["env_id"], "InsertBench/USBC-v1"])
    log = results.log_path(tmp_path / "running.json")
    log.write_text(json.dumps(header) + "\n" + json.dumps(dict(episode, wall_s=1800.0)) + "\n" + '{"env_id": "InsertB')
    size = log.stat().st_size
    assert main(["eval", "--status", "--out", str(tmp_path / "running.json")]) == 0
    status = capsys.readouterr().out
    assert "1 of 6 episodes finished, not complete" in status and "1/1" in status
    # The started task's 2 other episodes at its 1800 s so far; USB-C has no episode to go by.
    assert ("the started tasks (MetalPart-0.28mm-v1) need about 1.0 h more on 1 worker(s); not started, no "
            "estimate: USBC-v1") in status
    assert log.stat().st_size == size


HOLD_STILL = '''
class HoldStill:
    observations = ("ee_pose",)

    def reset(self, task_info):
        pass

    def act(self, obs):
        return obs["ee_pose"]


def make_policy(checkpoint=None):
    return HoldStill()
'''


@pytest.mark.parametrize("command", ["insertbench", "python -m insertbench"])
def test_an_import_path_policy_beside_the_user_is_found_by_the_workers(command, tmp_path):
    # docs/harness.md: an import path needs no installation. The console script's sys.path
    # does not hold the current directory; the workers must see it anyway.
    script = Path(sys.executable).with_name("insertbench")
    if command == "insertbench" and not script.exists():
        pytest.skip("no insertbench console script beside this Python")
    (tmp_path / "my_hold_still.py").write_text(HOLD_STILL)
    prefix = [str(script)] if command == "insertbench" else [sys.executable, "-m", "insertbench"]
    run = subprocess.run(prefix + ["eval", "--policy", "my_hold_still:make_policy", "--tasks", "Plug-v1",
                                   "--splits", "id", "--episodes", "1", "--workers", "1", "--max-steps", "2",
                                   "--quiet", "--out", "r.json"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    (episode,) = json.loads((tmp_path / "r.json").read_text())["episodes"]
    assert episode["steps"] == 2 and episode["failure_class"] == "timeout"
