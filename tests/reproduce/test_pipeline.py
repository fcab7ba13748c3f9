"""A tiny reproduction end to end (1 task, 2 demos, 10 training steps, 2 episodes per cell,
episodes cut at 30 steps): tables.md with the paper's numbers beside ours, the unranked
leaderboard view, nothing redone on a second --resume, and a run killed between stages
resumes to the same tables."""

import json
import os
import signal
import subprocess
import sys

import pytest

from insertbench.cli import main
from insertbench.harness import results
from insertbench.harness.episode import TIMING_FIELDS

pytest.importorskip("torch")
pytest.importorskip("minari")

TASK = "MetalPart-0.28mm-v1"  # the fastest task to simulate
ARGS = ["reproduce", "--methods", "posedp", "--tasks", TASK, "--demos", "2", "--steps", "10", "--episodes", "2",
        "--max-steps", "30", "--workers", "2"]


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "run"
    assert main(ARGS + ["--out", str(out), "--quiet"]) == 0
    return out


def test_a_tiny_reproduction_writes_the_tables_beside_the_papers(tiny_run, capsys):
    tables = (tiny_run / "tables.md").read_text()
    doc = results.load(tiny_run / "results" / "posedp.json")
    assert len(doc["episodes"]) == 4 and doc["settings"]["episodes"] == 2 and doc["settings"]["max_steps"] == 30
    (row,) = [r for r in doc["summary"] if r["env_id"] == f"InsertBench/{TASK}" and r["split"] == "id"]
    ours = f"{100 * row['success_rate']:.0f} [{100 * row['ci95'][0]:.0f}, {100 * row['ci95'][1]:.0f}]"
    # Table I, PoseDP: task 2 measured here beside the paper's 100; task 1 not run beside its 100.
    assert f"| PoseDP (`posedp`) | — / 100 | {ours} / 100 | — / 90 | — / 100 | — / 70 | — / 30 |" in tables
    assert "| SPOT (no recipe) | — / 100 | — / 70 |" in tables  # a paper row without a recipe here
    assert "## Table IV" in tables and "| PoseDP w/ DPE (`posedp`) |" in tables
    assert "Not the protocol" in tables and "Episodes cut at 30 steps" in tables
    assert (tiny_run / "success_vs_clearance.png").stat().st_size > 0
    assert "# InsertBench results (unranked)" in (tiny_run / "README.md").read_text()
    timings = json.loads((tiny_run / "timings.json").read_text())
    assert set(timings) == {"demos", "train", "eval"}

    # A finished run resumed: every unit is kept, nothing is redone.
    stamps = {p: p.stat().st_mtime_ns for p in (tiny_run / "results" / "posedp.json",
                                                tiny_run / "checkpoints" / "posedp" / "MetalPart-0.28mm.safetensors")}
    assert main(ARGS + ["--out", str(tiny_run), "--resume"]) == 0
    err = capsys.readouterr().err
    assert err.count("already done: kept") == 3  # the dataset, the checkpoint, the results
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    with pytest.raises(SystemExit, match="holds a reproduction: continue it with --resume"):
        main(ARGS + ["--out", str(tiny_run), "--quiet"])
    with pytest.raises(SystemExit, match="cannot resume .* profile differ"):
        main(ARGS + ["--steps", "11", "--out", str(tiny_run), "--resume", "--quiet"])  # the last --steps counts


def test_the_unranked_leaderboard_view_of_a_reproduction(tiny_run, capsys):
    # The smoke run's file is rejected (episodes cut short): the view says why, and exits 1.
    assert main(["leaderboard", "--results", str(tiny_run)]) == 1
    assert "episodes were cut at max_steps=30" in capsys.readouterr().out
    assert "2 episodes per task and split where the leaderboard needs 100" in (tiny_run / "README.md").read_text()


def test_a_reproduction_killed_between_stages_resumes_to_the_same_tables(tiny_run, tmp_path):
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "insertbench", *ARGS, "--out", str(out)], stderr=subprocess.PIPE,
                            stdout=subprocess.DEVNULL, text=True, start_new_session=True)
    try:
        for line in proc.stderr:
            if line.startswith("[2/4 train 1/1] finished"):
                os.killpg(proc.pid, signal.SIGKILL)  # between training and evaluation
                break
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    checkpoint = out / "checkpoints" / "posedp" / "MetalPart-0.28mm.safetensors"
    trained = checkpoint.stat().st_mtime_ns
    assert not (out / "tables.md").exists()
    assert main(ARGS + ["--out", str(out), "--resume", "--quiet"]) == 0
    assert checkpoint.stat().st_mtime_ns == trained  # not retrained
    assert (out / "tables.md").read_text() == (tiny_run / "tables.md").read_text()
    episodes = [results.load(run / "results" / "posedp.json")["episodes"] for run in (out, tiny_run)]
    untimed = [[{k: v for k, v in e.items() if k not in TIMING_FIELDS} for e in eps] for eps in episodes]
    assert untimed[0] == untimed[1]  # every episode bit for bit, as an uninterrupted run's
