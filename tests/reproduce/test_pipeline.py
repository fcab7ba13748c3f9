"""A tiny reproduction end to end (1 task, 2 demos, 2 training seeds of 10 steps, 2 episodes
per cell and seed, episodes cut at 30 steps): tables.md with the paper's numbers beside ours, the unranked
leaderboard view, nothing redone on a second --resume, and a run killed between stages
resumes to the same tables. Then the stages' plumbing with commands recorded, not run: each
method's demonstration count, datasets shared, a pre-stage run once for the recipes that
name it and never redone, commands checked against the parser, the profiles' methods."""

import dataclasses
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from insertbench.cli import main
from insertbench.demos.dataset import dataset_id
from insertbench.harness import results
from insertbench.harness.backends import Backend, CommandResult
from insertbench.harness.episode import TIMING_FIELDS
from insertbench.harness.summary import wilson_interval
from insertbench.reproduce import pipeline
from insertbench.reproduce.pipeline import ReproduceConfig, ReproduceError, _Run
from insertbench.reproduce.profiles import PROFILES
from insertbench.reproduce.recipes import DatasetSpec, PreStage, Recipe, load_recipes

pytest.importorskip("torch")
pytest.importorskip("minari")

TASK = "MetalPart-0.28mm-v1"  # the fastest task to simulate
ARGS = ["reproduce", "--methods", "posedp", "--tasks", TASK, "--demos", "2", "--steps", "10", "--episodes", "2",
        "--max-steps", "30", "--seeds", "0,1", "--workers", "2"]
CHECKPOINT = Path("checkpoints", "posedp", "seed1", "MetalPart-0.28mm.safetensors")


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "run"
    assert main(ARGS + ["--out", str(out), "--quiet"]) == 0
    return out


def test_a_tiny_reproduction_writes_the_tables_beside_the_papers(tiny_run, capsys):
    tables = (tiny_run / "tables.md").read_text()
    docs = [results.load(tiny_run / "results" / f"posedp-seed{k}.json") for k in (0, 1)]
    assert [d["policy"]["training"]["seed"] for d in docs] == [0, 1]
    for doc in docs:
        assert len(doc["episodes"]) == 4 and doc["settings"]["episodes"] == 2 and doc["settings"]["max_steps"] == 30
    # The seeds' episodes pooled: 4 per cell.
    k = sum(r["successes"] for d in docs for r in d["summary"] if r["split"] == "id")
    lo, hi = wilson_interval(k, 4)
    ours = f"{100 * k / 4:.0f} [{100 * lo:.0f}, {100 * hi:.0f}]"
    # Table I, PoseDP: task 2 measured here beside the paper's 100; task 1 not run beside its 100.
    assert f"| PoseDP (`posedp`) | — / 100 | {ours} / 100 | — / 90 | — / 100 | — / 70 | — / 30 |" in tables
    assert "| SPOT (not run) | — / 100 | — / 70 |" in tables  # a paper row no method of this run claims
    assert "## Table IV" in tables and "| PoseDP w/ DPE (`posedp`) |" in tables
    assert "Not the protocol" in tables and "Episodes cut at 30 steps" in tables
    assert (tiny_run / "success_vs_clearance.png").stat().st_size > 0
    assert "# InsertBench results (unranked)" in (tiny_run / "README.md").read_text()
    timings = json.loads((tiny_run / "timings.json").read_text())
    assert set(timings) == {"demos", "train", "eval"}

    # A finished run resumed: every unit is kept, nothing is redone.
    stamps = {p: p.stat().st_mtime_ns for p in (tiny_run / "results" / "posedp-seed1.json", tiny_run / CHECKPOINT)}
    assert main(ARGS + ["--out", str(tiny_run), "--resume"]) == 0
    err = capsys.readouterr().err
    assert err.count("already done: kept") == 5  # the dataset, two checkpoints, two results files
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
            if line.startswith("[2/4 train 2/2] finished"):
                os.killpg(proc.pid, signal.SIGKILL)  # between training and evaluation
                break
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    checkpoint = out / CHECKPOINT
    trained = checkpoint.stat().st_mtime_ns
    assert not (out / "tables.md").exists()
    assert main(ARGS + ["--out", str(out), "--resume", "--quiet"]) == 0
    assert checkpoint.stat().st_mtime_ns == trained  # not retrained
    assert (out / "tables.md").read_text() == (tiny_run / "tables.md").read_text()
    episodes = [results.load(run / "results" / "posedp-seed1.json")["episodes"] for run in (out, tiny_run)]
    untimed = [[{k: v for k, v in e.items() if k not in TIMING_FIELDS} for e in eps] for eps in episodes]
    assert untimed[0] == untimed[1]  # every episode bit for bit, as an uninterrupted run's


# ------------------------------------------------------------------------------------------
# The stages' plumbing with recipes whose commands are not run: a backend that records each
# command and writes the file its --out names, as the command would when finished.

PLUG, USBC = "InsertBench/Plug-v1", "InsertBench/USBC-v1"
ENCODER = PreStage("test-encoder", ("pretrain", "rgbd-encoder", "--steps", "{steps}", "--out", "{out}", "--quiet"),
                   steps={"quick": 3})
RPDP = Recipe(method="rpdp", train=("train", "rpdp", "--dataset", "{dataset}", "--steps", "{steps}", "--out", "{out}",
                                    "--pretrained", "{pretrained}", "--resume"),
              steps={"quick": 4}, dataset=DatasetSpec("pose+rgbd"), pretrain=ENCODER)
FAKE_RECIPES = {
    "rpdp": RPDP,
    "rpdp-cat": dataclasses.replace(RPDP, method="rpdp-cat", train=tuple(a.replace("rpdp", "rpdp-cat") for a in RPDP.train)),
    "act": Recipe(method="act", train=("train", "act", "--dataset", "{dataset}", "--steps", "{steps}", "--out", "{out}"),
                  steps={"quick": 5}, dataset=DatasetSpec("images", demos=4)),
}
PROFILE = dataclasses.replace(PROFILES["quick"], tasks=(PLUG, USBC), demos=2)


class RecordingBackend(Backend):
    def __init__(self):
        self.argvs = []  # the insertbench arguments of every command, in the order they ran

    def run_commands(self, commands, on_done):
        for cmd in commands:
            argv = cmd.argv[2:]  # after "-m insertbench"
            self.argvs.append(argv)
            if "--out" in argv:
                Path(argv[argv.index("--out") + 1]).write_bytes(b"done")
            on_done(cmd, CommandResult(0, 0.0, ""))


def _stages(out, profile=PROFILE, recipes=FAKE_RECIPES):
    """demos -> pretrain -> train of ``recipes`` into ``out``: the commands run, by kind."""
    run = _Run(ReproduceConfig(out=out, profile=profile, workers=1, progress=True), recipes, out)
    run.check_commands()
    backend = RecordingBackend()
    for stage in (run.demos, run.pretrain, run.train):
        stage(backend)
    return {kind: [(i, a) for i, a in enumerate(backend.argvs) if a[0] == kind] for kind in ("demos", "pretrain", "train")}


def _arg(argv, flag):
    return argv[argv.index(flag) + 1]


def test_each_method_gets_its_demonstration_count_and_equal_specs_share_a_dataset(tmp_path):
    ran = _stages(tmp_path / "run")
    made = sorted((_arg(a, "--task"), _arg(a, "--obs"), _arg(a, "--n")) for _, a in ran["demos"])
    assert made == [(PLUG, "images", "4"), (PLUG, "pose+rgbd", "2"), (USBC, "images", "4"), (USBC, "pose+rgbd", "2")]
    datasets = {(a[1], _arg(a, "--out").rsplit("/", 1)[1]): _arg(a, "--dataset") for _, a in ran["train"]}
    assert datasets[("act", "USBC.safetensors")] == dataset_id(USBC, "images", n=4) == "insertbench/usbc/scripted-images-n4-v1"
    assert datasets[("rpdp", "Plug.safetensors")] == datasets[("rpdp-cat", "Plug.safetensors")] == \
        dataset_id(PLUG, "pose+rgbd", n=2)
    # --demos (recipe_demos False): one count for every method, its own included.
    ran = _stages(tmp_path / "smoke", dataclasses.replace(PROFILE, recipe_demos=False))
    assert {(_arg(a, "--obs"), _arg(a, "--n")) for _, a in ran["demos"]} == {("images", "2"), ("pose+rgbd", "2")}


def test_a_pre_stage_runs_once_for_its_recipes_before_their_training_and_never_again(tmp_path, capsys):
    out = tmp_path / "run"
    ran = _stages(out)
    encoder = out / "pretrained" / "test-encoder.safetensors"
    ((at, pre),) = ran["pretrain"]  # one run for rpdp and rpdp-cat
    assert _arg(pre, "--out") == str(encoder) and _arg(pre, "--steps") == "3"
    assert all(i > at for i, _ in ran["train"]) and len(ran["train"]) == 6
    readers = sorted(a[1] for _, a in ran["train"] if "--pretrained" in a)
    assert readers == ["rpdp", "rpdp", "rpdp-cat", "rpdp-cat"]
    assert {_arg(a, "--pretrained") for _, a in ran["train"] if "--pretrained" in a} == {str(encoder)}
    assert "[2/5 pretrain 1/1] test-encoder (3 steps) done" in capsys.readouterr().err

    # Resumed after a kill during the trainings: the finished pre-stage is kept, only the
    # missing checkpoint is trained, from the same encoder.
    stamp = encoder.stat().st_mtime_ns
    (out / "checkpoints" / "rpdp-cat" / "USBC.safetensors").unlink()
    ran = _stages(out)
    assert ran["pretrain"] == [] and encoder.stat().st_mtime_ns == stamp
    assert "test-encoder (3 steps) already done: kept" in capsys.readouterr().err
    ((_, train),) = ran["train"]
    assert train[1] == "rpdp-cat" and _arg(train, "--out").endswith("rpdp-cat/USBC.safetensors")
    assert _arg(train, "--pretrained") == str(encoder)


def test_runs_without_a_pre_stage_show_four_stages(tmp_path, capsys):
    ran = _stages(tmp_path / "run", recipes={"act": FAKE_RECIPES["act"]})
    assert ran["pretrain"] == [] and not (tmp_path / "run" / "pretrained").exists()
    assert "[2/4 train 2/2] finished" in capsys.readouterr().err  # as before pre-stages existed


def test_recipes_whose_commands_do_not_parse_or_whose_pre_stages_clash_are_refused(tmp_path):
    typo = Recipe(method="act", train=("train", "act", "--dataset", "{dataset}", "--stpes", "{steps}", "--out", "{out}"),
                  steps={"quick": 5})
    with pytest.raises(ReproduceError, match="recipe act: its command does not parse: insertbench train act"):
        _stages(tmp_path / "typo", recipes={"act": typo})
    other = dataclasses.replace(FAKE_RECIPES["rpdp-cat"], pretrain=dataclasses.replace(ENCODER, steps={"quick": 9}))
    with pytest.raises(ValueError, match="its pre-stage 'test-encoder' differs from another recipe's"):
        _stages(tmp_path / "clash", recipes={"rpdp": RPDP, "rpdp-cat": other})


def test_the_quick_profile_runs_posedp_and_spot_unless_told_otherwise(tmp_path, monkeypatch):
    def no_backend(*args):
        raise RuntimeError("stopped before the stages")

    monkeypatch.setattr(pipeline, "make_backend", no_backend)
    for argv, methods in ((["--profile", "quick"], ["posedp", "spot"]), (["--profile", "full"], sorted(load_recipes())),
                          (["--methods", "rpdp,act"], ["rpdp", "act"])):
        out = tmp_path / "-".join(argv)
        with pytest.raises(RuntimeError, match="stopped before the stages"):
            main(["reproduce", *argv, "--out", str(out), "--quiet"])
        manifest = json.loads((out / "reproduce.json").read_text())
        assert manifest["methods"] == methods
        assert {m: manifest["demos"][m] for m in methods} == {m: 50 if m in ("act", "rise") else 10 for m in methods}


def test_several_training_seeds_train_and_evaluate_each_method_once_per_seed(tmp_path, monkeypatch):
    seeded = dataclasses.replace(FAKE_RECIPES["act"], train=(*FAKE_RECIPES["act"].train, "--seed", "{seed}"))
    out, profile = tmp_path / "run", dataclasses.replace(PROFILE, seeds=(0, 2))
    ran = _stages(out, profile, {"act": seeded})
    trained = sorted((_arg(a, "--seed"), _arg(a, "--out")) for _, a in ran["train"])
    assert trained == [(str(k), str(out / "checkpoints" / "act" / f"seed{k}" / f"{t}.safetensors"))
                       for k in (0, 2) for t in ("Plug", "USBC")]
    assert len(ran["demos"]) == 2  # the seeds share the demonstrations (one dataset per task)

    evaluated = []
    monkeypatch.setattr(pipeline, "evaluate", lambda config, backend: evaluated.append((config.checkpoint, config.out)))
    _Run(ReproduceConfig(out=out, profile=profile, workers=1, progress=False), {"act": seeded}, out).evaluate(None)
    assert evaluated == [(str(out / "checkpoints" / "act" / f"seed{k}"), str(out / "results" / f"act-seed{k}.json"))
                         for k in (0, 2)]

    # A recipe that fixes its own seed cannot train several.
    with pytest.raises(ValueError, match=r"recipe act: its training command fixes its own seed \(no \{seed\}\), so it "
                                         "cannot train the seeds 0, 2"):
        pipeline.reproduce(ReproduceConfig(out=tmp_path / "fixed", profile=profile, methods=("act",), progress=False),
                           {"act": FAKE_RECIPES["act"]})
    assert not (tmp_path / "fixed").exists()


def test_seeds_are_distinct_whole_numbers(tmp_path):
    for bad in ((), (0, 0), (-1,), (True,), (1.5,)):
        with pytest.raises(ValueError, match="seeds must be distinct whole numbers >= 0"):
            dataclasses.replace(PROFILE, seeds=bad)
    with pytest.raises(SystemExit):
        main(["reproduce", "--seeds", "0,one", "--out", str(tmp_path / "x")])
