"""benchmarks/map_cells.py: a map takes from an evaluation's results only the cells whose
env is the evaluation's task as this code makes it (noise_map --reference)."""

import argparse
import json
import math
import sys
from pathlib import Path

import pytest

from insertbench.harness import results

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from map_cells import EPISODE_FIELDS, Cell, format_table, results_cells, run_chains, run_map, summary  # noqa: E402

ENV = "InsertBench/MetalPart-0.28mm-v1"


def _running_eval(tmp_path, tasks, policy="pose-servo", **settings) -> Path:
    """The log of a running evaluation with episodes 0-2 of ENV's id split."""
    header = {"schema_version": results.SCHEMA_VERSION, "policy": {"id": policy}, "seeds": {"mode": "public"},
              "git": {"commit": "c0ffee"},
              "settings": {"batch_size": 1, "max_steps": None, **settings}, "tasks": tasks}
    episodes = [{"env_id": ENV, "split": "id", **{k: i if k == "index" else 0.5 for k in EPISODE_FIELDS}}
                for i in range(3)]
    out = tmp_path / "pose-servo.json"
    results.log_path(out).write_text("".join(json.dumps(x) + "\n" for x in (header, *episodes)))
    return out


def _cell(episodes=3, **kwargs):
    return Cell(dict(kwargs, episodes=episodes), ENV, kwargs, episodes=episodes)


def test_only_cells_of_the_evaluations_own_env_are_taken(tmp_path, capsys):
    out = _running_eval(tmp_path, results.task_fingerprints([ENV]))
    same = _cell(pose_noise_scale=1.0, compliance="aloha")  # the registered defaults, spelled out
    cells = [same,
             _cell(pose_noise_scale=0.5, compliance="aloha"),  # another noise scale
             _cell(pose_noise_scale=1.0, compliance="stiff"),  # other physics
             _cell(episodes=4, pose_noise_scale=1.0)]  # more episodes than the evaluation has yet
    given = results_cells(cells, out, "pose-servo")
    assert list(given) == [same.key()]
    assert [e["index"] for e in given[same.key()]["episodes"]] == [0, 1, 2]
    assert given[same.key()]["commit"] == "c0ffee" and given[same.key()]["from"] == str(out)
    err = capsys.readouterr().err
    assert err.count("its task record differs from this code's env") == 2
    assert "it has 3 of the cell's 4 episodes so far" in err


def test_a_results_file_of_other_physics_or_another_run_vouches_for_nothing(tmp_path):
    tasks = results.task_fingerprints([ENV])
    tasks[ENV]["physics_hash"] = "0" * 16  # written by code with another timestep, compliance...
    assert results_cells([_cell(pose_noise_scale=1.0)], _running_eval(tmp_path, tasks), "pose-servo") == {}
    for policy, settings in (("scripted", {}), ("pose-servo", {"batch_size": 4}), ("pose-servo", {"max_steps": 30})):
        out = _running_eval(tmp_path, results.task_fingerprints([ENV]), policy, **settings)
        with pytest.raises(SystemExit, match="not an unbatched, uncut run of pose-servo"):
            results_cells([_cell(pose_noise_scale=1.0)], out, "pose-servo")


def test_cells_a_running_evaluation_will_finish_are_awaited(tmp_path):
    planned = _running_eval(tmp_path, results.task_fingerprints([ENV]), splits=["id"], episodes=100)
    finished, unfinished = _cell(pose_noise_scale=1.0), _cell(episodes=4, pose_noise_scale=1.0)
    other_physics, other_split = _cell(episodes=4, pose_noise_scale=0.5), Cell({"ood": 1}, ENV, split="ood", episodes=4)
    awaited = []
    given = results_cells([finished, unfinished, other_physics, other_split], planned, "pose-servo", awaited)
    assert list(given) == [finished.key()] and awaited == [unfinished]
    # A run planned for fewer episodes than the cell's never finishes it.
    short = _running_eval(tmp_path, results.task_fingerprints([ENV]), splits=["id"], episodes=3)
    awaited = []
    results_cells([unfinished], short, "pose-servo", awaited)
    assert awaited == []


def _fake_wave(rates: dict, waves: list):
    """A run_wave that records each wave and gives cell c round(rates[c] * 4) successes of 4."""
    def run_wave(cells, resume):
        waves.append(([c.params["e"] for c in cells], resume))
        return [{"key": c.key(), "params": c.params,
                 "episodes": [{"success": i < round(rates[c.params["e"]] * 4)} for i in range(4)]} for c in cells]
    return run_wave


def test_a_chain_stops_after_its_first_cell_with_no_success():
    cells = {e: Cell({"e": e}, ENV, episodes=4) for e in ("0", "a1", "a2", "a3", "b1", "b2")}
    rates = {"0": 1.0, "a1": 0.5, "a2": 0.0, "a3": 1.0, "b1": 0.25, "b2": 0.0}
    waves = []
    chains = [[cells[e] for e in ("0", "a1", "a2", "a3")], [cells[e] for e in ("0", "b1", "b2")]]
    done, skipped = run_chains(chains, _fake_wave(rates, waves), resume=False)
    # The shared zero cell runs once; then one cell of each live chain per wave; a3 is past a2's 0/4.
    assert waves == [(["0"], False), (["a1", "b1"], True), (["a2", "b2"], True)]
    assert sorted(r["params"]["e"] for r in done.values()) == ["0", "a1", "a2", "b1", "b2"]
    assert [c.params["e"] for c in skipped] == ["a3"]


def test_a_zero_error_cell_with_no_success_stops_every_chain_through_it():
    cells = {e: Cell({"e": e}, ENV, episodes=4) for e in ("0", "a1", "b1")}
    waves = []
    done, skipped = run_chains([[cells["0"], cells["a1"]], [cells["0"], cells["b1"]]],
                               _fake_wave({"0": 0.0, "a1": 1.0, "b1": 1.0}, waves), resume=True)
    assert waves == [(["0"], True)] and list(done) == [cells["0"].key()]
    assert sorted(c.params["e"] for c in skipped) == ["a1", "b1"]


def test_a_map_keeps_the_cells_past_a_stop_that_an_earlier_run_finished(tmp_path, capsys):
    cells = [Cell({"e": e}, ENV, episodes=2) for e in ("0", "a1", "a2", "a3")]
    wins = {"0": 2, "a1": 0, "a2": 1}  # a3 never ran; a2 did, before the stop rule was asked for
    out = tmp_path / "map.jsonl"
    out.write_text("".join(json.dumps({"key": c.key(), "params": c.params, "wall_s": 1.0, "commit": "c0ffee",
                                       "episodes": [dict.fromkeys(EPISODE_FIELDS, 0.5) | {"success": i < wins[e]}
                                                    for i in range(2)]}) + "\n"
                           for c, e in zip(cells, wins)))
    args = argparse.Namespace(out=out, resume=True, workers=1, episodes=2, split="id", figure=tmp_path / "f.png",
                              quick=False)
    drawn = []
    results = run_map(args, cells, worker=None, columns=["e"], plot=lambda r, path, title: drawn.append(title),
                      figure=tmp_path / "f.png", title="t", chains=[cells])
    assert [r["params"]["e"] for r in results] == ["0", "a1", "a2"]
    printed = capsys.readouterr()
    out_text = printed.out
    # The map ran in two waves ("0", then "a1"), both from the file: its resume is told once, for all its cells.
    assert [line for line in printed.err.splitlines() if line.startswith("resuming")] == \
        [f"resuming {out}: 3 of 4 cells finished, 0 episodes of the others"]
    assert "not run (a smaller error of its sweep scored 0/2): {'e': 'a3'}" in out_text
    assert "{'e': 'a2'}" not in out_text.split("not run")[-1]
    assert drawn == ["t, each sweep stopped after its first 0/N cell, 2 id episodes per cell"]


def test_a_cell_tells_its_median_grasp_slip_and_an_old_map_shows_none():
    episodes = [dict.fromkeys(EPISODE_FIELDS, 0.5) | {"success": True, "grasp_slip_deg": d} for d in (0.2, 3.0, 1.0)]
    cell = {"params": {"e": "a"}, "episodes": episodes, "wall_s": 3.0}
    assert summary(cell)["median_slip_deg"] == 1.0
    old = {**cell, "episodes": [{k: v for k, v in e.items() if k != "grasp_slip_deg"} for e in episodes]}
    assert math.isnan(summary(old)["median_slip_deg"])
    header, line = format_table(["e"], [cell]).splitlines()
    end = header.index("slip deg") + len("slip deg")  # the columns are right-aligned under their heads
    assert line[end - 8:end].strip() == "1.00"
