"""Shared by benchmarks/envelope.py and benchmarks/noise_map.py: a map is a list of cells,
each a number of episodes of one policy in one env configuration.

The cells need env kwargs the evaluation harness does not pass (``compliance=``,
``pose_noise_scale=``, any ``clearance_mm``: ``EvalConfig`` takes registered ids only), so
each cell makes its env with ``gymnasium.make`` and runs the harness's own episode loop
(insertbench.harness.episode.run_episode: the same records and failure classes) on the
harness's public ``id`` seeds (insertbench.harness.seeds), episode i of every cell on the
same seeds, so cells compare pairwise. Cells run in worker processes (one env each); each
finished cell is appended to a JSONL file, which ``--resume`` reads to skip it. Each finished
episode is appended as it ends to ``<out>.episodes.jsonl``, from which ``--resume``
continues an unfinished cell at its next episode (episode i runs on its own seeds, so the
continued cell equals an uninterrupted one).
"""

from __future__ import annotations

import argparse
import collections
import itertools
import json
import multiprocessing
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from insertbench.harness.results import git_state
from insertbench.harness.runner import default_workers
from insertbench.harness.summary import wilson_interval
from insertbench.parent_watch import exit_with_parent

# Per-episode fields a map keeps (of the harness's episode record). The grasp slip tells how
# an aim error was absorbed (the part turning in the fingers, or the arm yielding); maps
# written before it was kept lack it and the last two.
EPISODE_FIELDS = ("index", "seed", "success", "failure_class", "sim_time_s", "success_time_s", "final_depth_mm",
                  "lateral_error_mm", "max_penetration_um", "physics_valid", "wall_s", "max_wall_penetration_um",
                  "grasp_slip_mm", "grasp_slip_deg")


@dataclass(frozen=True)
class Cell:
    """One cell: ``params`` name it (JSON data, the table's and the figure's coordinates);
    ``env_id`` and ``env_kwargs`` make its env; ``task_id`` is the id the policy is told."""

    params: dict
    env_id: str
    env_kwargs: dict = field(default_factory=dict)
    task_id: str | None = None  # default: env_id
    split: str = "id"
    episodes: int = 30
    log: str | None = None  # episode log (JSONL) the cell continues from and appends to; not in key()

    def key(self) -> str:
        """What a resumed run matches finished cells by: the parameters and the protocol."""
        return json.dumps({"params": self.params, "env_id": self.env_id, "env_kwargs": self.env_kwargs,
                           "split": self.split, "episodes": self.episodes}, sort_keys=True)


def run_cell(cell: Cell, make_policy: Callable[[], object], env_kwargs: dict | None = None) -> dict:
    """The cell's episodes, in one env: ``{"key", "params", "episodes", "wall_s", "commit"}``
    (``wall_s``: the episodes' own wall times, summed). With ``cell.log``, the episodes
    already there for this cell are kept and each new one is appended as it ends.
    ``env_kwargs``: what the env is made with where the cell's own (JSON, its key) name an
    object instead (a compliance table by its name)."""
    from insertbench.harness.episode import EpisodeJob, run_episode
    from insertbench.harness.protocol import check_policy, is_privileged, make_env

    key, commit = cell.key(), git_state()["commit"]
    log = None if cell.log is None else Path(cell.log)
    episodes = [] if log is None else read_episodes(log).get(key, [])[:cell.episodes]
    if len(episodes) < cell.episodes:
        policy = make_policy()
        observations = check_policy(policy)
        env = make_env(cell.env_id, policy, **(cell.env_kwargs if env_kwargs is None else env_kwargs))
        try:
            for i in range(len(episodes), cell.episodes):
                job = EpisodeJob.of(cell.task_id or cell.env_id, cell.split, i)
                rec = run_episode(env, policy, job, observations, is_privileged(policy))
                episodes.append({k: rec[k] for k in EPISODE_FIELDS})
                if log is not None:  # one short write per line: workers' appends do not interleave
                    with log.open("a") as f:
                        f.write(json.dumps({"key": key, "commit": commit, "episode": episodes[-1]}) + "\n")
        finally:
            env.close()
    return {"key": key, "params": cell.params, "episodes": episodes, "wall_s": sum(e["wall_s"] for e in episodes),
            "commit": commit}


def results_cells(cells: list[Cell], path: Path, policy_id: str, awaited: list | None = None) -> dict[str, dict]:
    """The cells an evaluation of ``policy_id`` already measured, by key: its results file
    ``path`` (or, while it runs, its episode log) holds episodes 0..n-1 of the cell's split
    on the public seeds, with the harness's episode loop, as ``run_cell`` runs them. A cell
    qualifies only if its env is the file's task as this code makes it: the same env id,
    env kwargs the task record covers (``pose_noise_scale``, ``compliance``: the physics
    hash), and an equal task record (spec, assets, physics, noise, control rate); the file's
    run must be unbatched and uncut, as the cells are. Each cell passed over for its task
    record or its episodes is said on stderr, with the reason. ``awaited`` (a list), where
    given, receives the cells the run, still going on, will finish: their env and split in
    its plan, its task record theirs, too few of their episodes so far."""
    import gymnasium as gym

    import insertbench  # noqa: F401  (registers the ids)
    from insertbench.harness import results

    header, episodes, complete = results.read_run(path)
    s, p = header["settings"], header["policy"]
    if (p["id"], header["seeds"]["mode"], s.get("batch_size", 1), s["max_steps"]) != (policy_id, "public", 1, None):
        raise SystemExit(f"{path}: not an unbatched, uncut run of {policy_id} on the public seeds")
    given = {}
    for cell in cells:
        why = None
        if set(cell.env_kwargs) - {"pose_noise_scale", "compliance"} or cell.task_id not in (None, cell.env_id):
            continue  # an env the results file's task records cannot vouch for
        if cell.env_id not in header["tasks"]:
            continue
        env = gym.make(cell.env_id, disable_env_checker=True, **cell.env_kwargs)
        ours = results.fingerprint(env.unwrapped)
        env.close()
        if header["tasks"][cell.env_id] != ours:
            why = "its task record differs from this code's env (physics, noise or spec)"
        eps = sorted((e for e in episodes if e["env_id"] == cell.env_id and e["split"] == cell.split
                      and e["index"] < cell.episodes), key=lambda e: e["index"])
        if why is None and [e["index"] for e in eps] != list(range(cell.episodes)):
            why = f"it has {len(eps)} of the cell's {cell.episodes} episodes so far"
            if (awaited is not None and not complete and cell.split in s["splits"]
                    and s["episodes"] >= cell.episodes):
                awaited.append(cell)
        if why is not None:
            print(f"  {cell.params}: not taken from {path}: {why}", file=sys.stderr)
            continue
        kept = [{k: e[k] for k in EPISODE_FIELDS} for e in eps]
        given[cell.key()] = {"key": cell.key(), "params": cell.params, "episodes": kept,
                             "wall_s": sum(e["wall_s"] for e in kept), "commit": header["git"]["commit"],
                             "from": str(path)}
    return given


def episode_log_path(out: Path) -> Path:
    """Where a map's finished episodes go as they end (beside its JSONL of finished cells)."""
    return out.with_name(out.name + ".episodes.jsonl")


def read_episodes(path: Path) -> dict[str, list[dict]]:
    """The episode log's episodes by cell key (a torn last line is dropped: that episode runs again)."""
    return _episodes_by_cell(_json_lines(path))


def _episodes_by_cell(rows: list[dict]) -> dict[str, list[dict]]:
    """Episode-log rows by cell key, each cell's kept only while its indices run 0, 1, 2, ..."""
    cells: dict[str, list[dict]] = {}
    for row in rows:
        episodes = cells.setdefault(row["key"], [])
        if row["episode"]["index"] == len(episodes):
            episodes.append(row["episode"])
    return cells


def run_cells(cells: list[Cell], worker: Callable[[Cell], dict], workers: int, out: Path | None,
              resume: bool, given: dict[str, dict] | None = None, announce: bool = True) -> list[dict]:
    """Every cell's result, in ``cells``' order: those finished in ``out`` (with ``resume``),
    then those in ``given`` (by key: results measured elsewhere, e.g. ``results_cells``), the
    others from ``worker(cell)`` in ``workers`` processes, each appended to ``out`` as it
    ends. ``worker`` must be a module-level function (it is pickled). ``announce``: say what
    a resume finds (``report_resume``); a map run in waves says it once, for all its cells."""
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    log = None if out is None else episode_log_path(out)
    if out is not None and not resume:
        for path in (out, log):
            if path.exists() and path.stat().st_size:
                raise SystemExit(f"{path} holds finished work: continue with --resume, or delete it")
    done = read_finished(out) if resume and out is not None else {}
    todo = [c for c in cells if c.key() not in done]
    if resume and out is not None and announce:
        report_resume(cells, out)
    for cell in [c for c in todo if c.key() in (given or {})]:
        done[cell.key()] = given[cell.key()]
        if out is not None:
            out.parent.mkdir(parents=True, exist_ok=True)
            with out.open("a") as f:
                f.write(json.dumps(done[cell.key()]) + "\n")
        print(f"  {cell.params}: taken from {given[cell.key()]['from']}", file=sys.stderr)
    todo = [c for c in todo if c.key() not in done]
    if log is not None:
        todo = [replace(c, log=str(log)) for c in todo]
    if todo:
        if out is not None:
            out.parent.mkdir(parents=True, exist_ok=True)
        # Workers end with this process however it dies: a killed map's cell would otherwise
        # run on, appending to the episode log beside its --resume.
        with multiprocessing.get_context("spawn").Pool(min(workers, len(todo)), initializer=exit_with_parent,
                                                       maxtasksperchild=1) as pool:
            for result in pool.imap_unordered(worker, todo):
                done[result["key"]] = result
                if out is not None:
                    with out.open("a") as f:
                        f.write(json.dumps(result) + "\n")
                finished = sum(c.key() in done for c in cells)  # the out file may hold other cells too
                print(f"  {finished}/{len(cells)} cells: {result['params']} "
                      f"{sum(e['success'] for e in result['episodes'])}/{len(result['episodes'])} "
                      f"in {result['wall_s']:.0f} s", file=sys.stderr, flush=True)
    return [done[c.key()] for c in cells]


def report_resume(cells: list[Cell], out: Path) -> None:
    """Print how much of ``cells`` a resumed ``out`` holds, and warn if its work is from
    other commits than this checkout's."""
    done = read_finished(out)
    rows = _json_lines(episode_log_path(out))
    started = _episodes_by_cell(rows)
    todo = [c for c in cells if c.key() not in done]
    partial = sum(min(len(started.get(c.key(), [])), c.episodes) for c in todo)
    print(f"resuming {out}: {len(cells) - len(todo)} of {len(cells)} cells finished, "
          f"{partial} episodes of the others", file=sys.stderr)
    commit = git_state()["commit"]
    other = sorted({r.get("commit") for r in [*done.values(), *rows]} - {commit}, key=str)
    if other:  # the code changed between the parts of the run: the map mixes commits
        print(f"warning: {out} has work from commits {other}, this run is at {commit}", file=sys.stderr)


def run_chains(chains: list[list[Cell]], run_wave: Callable[[list[Cell], bool], list[dict]],
               resume: bool) -> tuple[dict[str, dict], list[Cell]]:
    """Cells in chains ordered by growing error (a sweep), each chain stopped after its first
    cell with no success: its larger errors are not run (taken to fail as well). Runs in
    waves, the next cell of every live chain at once (a cell may open several chains: the
    zero-error one), through ``run_wave(cells, resume)`` (``run_cells`` with its out file;
    after the first wave ``resume`` is True, the file then holding this run's own cells).
    Returns the results by key and the cells not run."""
    done: dict[str, dict] = {}
    pos = [0] * len(chains)
    for wave_number in itertools.count():
        for j, chain in enumerate(chains):  # past the finished cells; stop at a 0/N one
            while pos[j] < len(chain) and chain[pos[j]].key() in done:
                failed = not any(e["success"] for e in done[chain[pos[j]].key()]["episodes"])
                pos[j] = len(chain) if failed else pos[j] + 1
        wave = list({chain[i].key(): chain[i] for chain, i in zip(chains, pos) if i < len(chain)}.values())
        if not wave:
            break
        for result in run_wave(wave, resume or wave_number > 0):
            done[result["key"]] = result
    skipped = list({c.key(): c for chain in chains for c in chain if c.key() not in done}.values())
    return done, skipped


def read_finished(path: Path) -> dict[str, dict]:
    """Finished cells of a JSONL file by key (none if it does not exist). A torn last line
    (a run killed while writing) is dropped: that cell runs again."""
    return {result["key"]: result for result in _json_lines(path)}


def _json_lines(path: Path) -> list[dict]:
    """The JSON lines of ``path`` (none if it does not exist), a torn last line dropped."""
    if not path.exists():
        return []
    rows = []
    lines = path.read_text().splitlines()
    for n, line in enumerate(lines):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            if n == len(lines) - 1:
                break
            raise SystemExit(f"{path}:{n + 1} is not a JSON line: {line[:80]!r}") from None
    return rows


def summary(result: dict) -> dict:
    """Successes, rate, Wilson 95 % interval, failure classes, wall s per episode, the deepest
    penetration and the median grasp slip (NaN in maps that did not keep it) of a cell."""
    es = result["episodes"]
    k, n = sum(bool(e["success"]) for e in es), len(es)
    lo, hi = wilson_interval(k, n)
    fails = collections.Counter(e["failure_class"] for e in es if not e["success"])
    return {"successes": k, "episodes": n, "rate": k / n if n else float("nan"), "ci95": (lo, hi),
            "failures": dict(sorted(fails.items())), "wall_s_per_episode": result["wall_s"] / max(n, 1),
            "max_penetration_um": max((e["max_penetration_um"] for e in es), default=float("nan")),
            "median_slip_deg": (statistics.median(e["grasp_slip_deg"] for e in es)
                                if es and all("grasp_slip_deg" in e for e in es) else float("nan"))}


def format_table(columns: list[str], results: list[dict]) -> str:
    """One line per cell: its ``columns`` of params, then k/n, rate, Wilson 95 %, deepest
    penetration, median grasp slip, s per episode, failures."""
    width = {c: max(len(c), *(len(_fmt(r["params"][c])) for r in results)) for c in columns}
    head = " ".join(f"{c:>{width[c]}}" for c in columns)
    lines = [f"{head}  {'k/n':>7} {'rate':>5} {'Wilson 95 %':>13} {'pen um':>7} {'slip deg':>8} {'s/ep':>5}  failures"]
    for r in results:
        s = summary(r)
        fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "-"
        cells = " ".join(f"{_fmt(r['params'][c]):>{width[c]}}" for c in columns)
        lines.append(f"{cells}  {s['successes']:>3}/{s['episodes']:<3} {s['rate']:5.2f} "
                     f"[{s['ci95'][0]:.2f}, {s['ci95'][1]:.2f}] {s['max_penetration_um']:7.1f} "
                     f"{s['median_slip_deg']:8.2f} "
                     f"{s['wall_s_per_episode']:5.1f}  {fails}")
    return "\n".join(lines)


def _fmt(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def floats(text: str) -> list[float]:
    """A comma-separated list of numbers (an argparse type)."""
    return [float(v) for v in text.split(",")]


def add_arguments(parser: argparse.ArgumentParser, episodes: int, figure: Path, quick: str) -> None:
    """The options every map has: episodes per cell, split, workers, the JSONL, the figure."""
    parser.add_argument("--episodes", type=int, default=episodes, help="per cell")
    parser.add_argument("--split", default="id")
    parser.add_argument("--workers", type=int, default=min(2, default_workers()), help="processes, one cell each")
    parser.add_argument("--out", type=Path, default=None, help="JSONL of finished cells")
    parser.add_argument("--resume", action="store_true",
                        help="skip the cells finished in --out; continue unfinished ones at their next episode")
    parser.add_argument("--figure", type=Path, default=None, help=f"PNG (default {figure}; --quick: none)")
    parser.add_argument("--quick", action="store_true", help=f"smoke run: {quick}")


def run_map(args: argparse.Namespace, cells: list[Cell], worker: Callable[[Cell], dict], columns: list[str],
            plot: Callable[[list[dict], Path, str], None], figure: Path, title: str,
            given: dict[str, dict] | None = None, chains: list[list[Cell]] | None = None) -> list[dict]:
    """Run the cells (``add_arguments``' options; ``given``: cells measured elsewhere, as
    ``run_cells``; ``chains``: the cells as sweeps, each stopped after its first 0/N cell,
    as ``run_chains``), print the table, draw the figure (a ``--quick`` one only where
    ``--figure`` asks, with "smoke run" in its title)."""
    if args.resume and args.out is None:
        raise SystemExit("--resume needs --out")
    if chains is not None and given:
        raise ValueError("chains take no given cells")
    print(f"{len(cells)} cells x {args.episodes} {args.split} episodes, {args.workers} workers", flush=True)
    t0 = time.perf_counter()
    if chains is None:
        results = run_cells(cells, worker, args.workers, args.out, args.resume, given)
    else:
        if args.resume and args.out is not None:
            report_resume(cells, args.out)  # once for the map, not per wave
        done, skipped = run_chains(chains, lambda wave, resume: run_cells(wave, worker, args.workers, args.out, resume,
                                                                          announce=False), args.resume)
        # Cells past a chain's stop that an earlier run finished are measurements all the same.
        done.update(read_finished(args.out) if args.resume and args.out is not None else {})
        results = [done[c.key()] for c in cells if c.key() in done]
        title += ", each sweep stopped after its first 0/N cell"
        for cell in skipped:
            if cell.key() not in done:
                print(f"  not run (a smaller error of its sweep scored 0/{cell.episodes}): {cell.params}")
    print(format_table(columns, results))
    n = sum(len(r["episodes"]) for r in results)
    print(f"{n} episodes, {sum(r['wall_s'] for r in results):.0f} s of worker time, "
          f"{time.perf_counter() - t0:.0f} s wall")
    figure = args.figure or (None if args.quick else figure)
    if figure is not None:
        label = "smoke run (--quick), not a measurement: " if args.quick else ""
        plot(results, figure, f"{label}{title}, {args.episodes} {args.split} episodes per cell")
        print(f"figure: {figure}")
    return results
