"""``insertbench leaderboard``: check every results file under ``leaderboard/results/`` and
render ``leaderboard/README.md`` (the paper's tables: methods x six tasks + average, in
distribution and out of distribution) and ``success_vs_clearance.png``.

Each file gets a verdict:

- **rejected** (not shown, listed with the reason): not valid against the schema, or
  contradicting itself (``results.contradiction``: a success with invalid physics or shorter
  than the success hold, a task's clearance edited); a summary that disagrees with its
  episodes; an episode count other than the protocol's per task and split; public seeds
  that are not the public list; salted seeds that do not match the salt the leaderboard was
  given; episodes cut short (``max_steps``); a reference policy whose ``privileged`` flag or
  factory is not its own; an exact copy of another file.
- **stale** (shown, marked): written by another insertbench version or MuJoCo (every task),
  or, per task, for a task whose record (TaskSpec, asset, physics hash, noise, control rate)
  differs from the current task's: those numbers were measured on a different benchmark.
- **ok** (shown). A salted file whose seeds match the salt in ``INSERTBENCH_SEED_SALT`` is
  **verified**; without the salt its seeds cannot be checked and it is not.

A row is the files of one method and settings (``row_key``): they may differ in the training
seed (``policy.training.seed``) and in the tasks they ran. Each cell (task, split) of each
training seed comes from one file: the one that holds it fresh (so a rerun of the tasks
that changed brings a row up to date, without rerunning the rest), else the newest stale
one, marked. A second file holding a fresh cell that an earlier (by name) file of the row
and seed already holds is rejected: one measurement per cell. A cell pools the seeds'
successes with their Wilson interval, the per-seed range beside them. A file with a
training seed may hold fewer episodes than the protocol's; a row with fewer than that in a
cell is shown unranked.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from gymnasium.envs.registration import parse_env_id

import insertbench
from insertbench.harness import loading, reference, results
from insertbench.harness.paper import paper_rows
from insertbench.harness.seeds import SALT_ENV, episode_seeds, salt_digest
from insertbench.harness.summary import summarise, wilson_interval
from insertbench.tasks import registered_ids

LEADERBOARD_EPISODES = 100  # per task and split: the protocol
TABLE_SPLITS = (("id", "In distribution (`id`)"), ("ood", "Out of distribution (`ood`)"))
README_NAME, PLOT_NAME = "README.md", "success_vs_clearance.png"
# The file by which `insertbench reproduce`'s folder is known (its profile: the episode count).
REPRODUCTION_MANIFEST = "reproduce.json"
PRIVILEGED_MARK, VERIFIED_MARK = "†", "✓"

# The paper's methods, by the policy id their results file would carry: each gets a row,
# "—" until it has been run here.
PAPER_METHODS = ("act", "rise", "spot", "posedp", "rpdp")
# Sun et al., Tables I (id) and II (ood) (insertbench.harness.paper): shown for reference
# beside the simulated results, never validated or ranked with them.
PAPER_RESULTS = {"id": paper_rows("I"), "ood": paper_rows("II")}


@dataclass
class Verdict:
    path: Path
    status: str = "ok"  # ok | stale | rejected
    reasons: list[str] = field(default_factory=list)
    verified: bool = False
    doc: dict | None = None
    stale_tasks: dict[str, str] = field(default_factory=dict)  # env_id -> what changed

    def fresh(self, task: str) -> bool:
        return task not in self.stale_tasks

    def reject(self, reason: str) -> "Verdict":
        self.status = "rejected"
        self.reasons.append(reason)
        return self


@dataclass
class Report:
    verdicts: list[Verdict]
    readme: Path
    plot: Path


def current_state() -> dict:
    """What results are checked against: this insertbench, this MuJoCo, these tasks."""
    import mujoco

    return {"insertbench_version": insertbench.__version__, "mujoco": mujoco.__version__,
            "tasks": results.task_fingerprints(registered_ids())}


def check(doc: dict, path: Path, current: dict, required_episodes: int = LEADERBOARD_EPISODES,
          salt: str | None = None) -> Verdict:
    """The verdict on one results document (module doc)."""
    v = Verdict(path, doc=doc)
    try:
        results.validate(doc)
    except results.ResultsInvalid as exc:
        return v.reject(str(exc))
    settings = doc["settings"]
    unknown = [t for t in settings["tasks"] if t not in current["tasks"] or t not in doc["tasks"]]
    if unknown:
        return v.reject(f"unknown tasks or tasks without fingerprints: {', '.join(unknown)}")
    if settings["max_steps"] is not None:
        return v.reject(f"episodes were cut at max_steps={settings['max_steps']}: not the benchmark protocol")
    if settings["episodes"] != required_episodes and doc["policy"].get("training") is None:
        # A file of one training seed may hold fewer: its row pools the method's seeds (pool_rows).
        return v.reject(f"{settings['episodes']} episodes per task and split; "
                        f"the leaderboard needs {required_episodes}")
    cells = {(t, s): [] for t in settings["tasks"] for s in settings["splits"]}
    for e in doc["episodes"]:
        if (e["env_id"], e["split"]) not in cells:
            return v.reject(f"episode of {e['env_id']} / {e['split']} outside the run's tasks and splits")
        cells[(e["env_id"], e["split"])].append(e["index"])
    for (task, split), indices in cells.items():
        if sorted(indices) != list(range(settings["episodes"])):
            return v.reject(f"episode counts: {task} / {split} has {len(indices)} episodes "
                            f"(indices must be 0..{settings['episodes'] - 1}, each once)")
    recomputed = summarise(doc["episodes"], settings["tasks"], settings["splits"])
    difference = _first_difference(recomputed, doc["summary"])
    if difference:
        return v.reject(f"summary disagrees with its episodes: {difference}")
    seed_problem = _check_seeds(doc, salt, v)
    if seed_problem:
        return v.reject(seed_problem)
    reference_problem = _check_reference(doc["policy"])
    if reference_problem:
        return v.reject(reference_problem)

    stale = []  # what makes every task stale, then each stale task's own reason
    if doc["insertbench_version"] != current["insertbench_version"]:
        stale.append(f"insertbench {doc['insertbench_version']} (now {current['insertbench_version']})")
    if doc["software"]["mujoco"] != current["mujoco"]:
        stale.append(f"MuJoCo {doc['software']['mujoco']} (now {current['mujoco']})")
    if stale:
        v.stale_tasks = {task: "; ".join(stale) for task in settings["tasks"]}
    for task in settings["tasks"]:
        then, now = doc["tasks"][task], current["tasks"][task]
        changed = [k.replace("_", " ") for k in ("spec_hash", "asset_hash", "physics_hash", "pose_noise",
                                                           "pose_noise_scale", "control_hz")
                   if then[k] != now[k]]
        if changed:
            what = f"{', '.join(changed)} changed"
            stale.append(f"{task.split('/')[1]}: {what}")
            v.stale_tasks.setdefault(task, what)
    if stale:
        v.status = "stale"
        v.reasons.append("stale: " + "; ".join(stale))
    return v


def _check_seeds(doc: dict, salt: str | None, v: Verdict) -> str | None:
    """A rejection reason, or None (and ``v.verified`` / a note for salted files)."""
    mode = doc["seeds"]["mode"]
    if mode == "salted":
        if salt is None:
            v.reasons.append(f"salted seeds not checked (no {SALT_ENV}): not verified")
            return None
        if doc["seeds"]["salt_sha256"] != salt_digest(salt):
            return "salted with a different salt than the leaderboard's"
    key = salt if mode == "salted" else None
    wrong = [(e, want) for e in doc["episodes"]
             if (e["seed"], e["policy_seed"]) != ((want := episode_seeds(e["split"], e["index"], key)).env_seed,
                                                  want.policy_seed)]
    if wrong:
        e, want = wrong[0]
        return (f"foreign seeds: {len(wrong)} episodes are not on the {mode} seed list (e.g. {e['env_id']} "
                f"{e['split']} #{e['index']}: seed {e['seed']}, the list has {want.env_seed})")
    v.verified = mode == "salted"
    return None


def _check_reference(policy: dict) -> str | None:
    """A rejection reason for a file claiming a reference policy (by name or factory) with a
    privilege or a factory that is not the reference's, or None."""
    names = {name: eps[0].value for name, eps in loading.entry_points().items()
             if eps[0].value in reference.PRIVILEGED}
    target = policy["target"]
    if policy["id"] in names and target != names[policy["id"]]:
        return f"policy {policy['id']!r} is the reference policy {names[policy['id']]}, but the file's factory is {target}"
    if target in reference.PRIVILEGED and policy["privileged"] != reference.PRIVILEGED[target]:
        truth = "privileged (it acts on the true poses)" if reference.PRIVILEGED[target] else "not privileged"
        return f"{target} is {truth}; the file says privileged={policy['privileged']}"
    return None


def _reject_copies(verdicts: list[Verdict]) -> None:
    """Reject every file whose document equals an earlier (by name) file's: one run, one row."""
    seen: dict[str, Path] = {}
    for v in verdicts:
        if v.status == "rejected":
            continue
        key = json.dumps(v.doc, sort_keys=True)
        if key in seen:
            v.reject(f"an exact copy of {seen[key].name}")
        else:
            seen[key] = v.path


def _reject_repeated_cells(verdicts: list[Verdict]) -> None:
    """Reject a file holding a fresh cell (task, split) that an earlier (by name) file of the
    same row (``row_key``) and training seed already holds fresh: one measurement per cell."""
    seen: dict[tuple, Path] = {}
    for v in verdicts:
        if v.status == "rejected":
            continue
        key = (row_key(v.doc), _training_seed(v.doc))
        cells = [(r["env_id"], r["split"]) for r in v.doc["summary"] if v.fresh(r["env_id"])]
        taken = [c for c in cells if (key, c) in seen]
        if taken:
            task, split = taken[0]
            seed = "" if key[1] is None else f" and training seed {key[1]}"
            v.reject(f"{task} / {split} of this method, settings{seed} is already in "
                     f"{seen[key, taken[0]].name}: one file per cell")
        else:
            seen.update({(key, c): v.path for c in cells})


def _training_seed(doc: dict) -> int | None:
    training = doc["policy"].get("training")
    return None if training is None else training["seed"]


def _seed_order(seed: int | None) -> int:
    return -1 if seed is None else seed  # a method without training seeds has the one, None


def _first_difference(a, b, where: str = "summary") -> str | None:
    if isinstance(a, dict) and isinstance(b, dict):
        if a.keys() != b.keys():
            return f"{where}: keys {sorted(a)} vs {sorted(b)}"
        return next((d for k in a if (d := _first_difference(a[k], b[k], f"{where}.{k}"))), None)
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} rows recomputed, {len(b)} stored"
        return next((d for i, (x, y) in enumerate(zip(a, b)) if (d := _first_difference(x, y, f"{where}[{i}]"))), None)
    if isinstance(a, float) or isinstance(b, float):
        if a is None or b is None or not math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12):
            return f"{where}: recomputed {a}, stored {b}"
        return None
    return None if a == b else f"{where}: recomputed {a!r}, stored {b!r}"


# ------------------------------------------------------------------------------ render
def _tasks_version() -> str:
    """'v1': the version of the registered ids (one for all)."""
    versions = {parse_env_id(env_id)[2] for env_id in registered_ids()}
    if len(versions) != 1:
        raise RuntimeError(f"the registered ids mix versions {sorted(versions)}")
    return f"v{versions.pop()}"


def _task_label(env_id: str) -> str:
    name = parse_env_id(env_id)[1]  # without the version: the tasks' (all one, in the intro)
    return name.replace("MetalPart-", "MetalPart ").replace("mm", " mm").replace("USBC", "USB-C")


# What the files of one row may differ in: how and where they were run (provenance, workers,
# physics threads), the checkpoint (one per training seed), the episode count, the seed itself,
# and the tasks they ran (with their records: staleness is per task, and each cell is taken
# from the file that holds it fresh).
_NOT_IN_ROW_KEY = {"policy": ("checkpoint", "checkpoint_sha256", "training"),
                   "settings": ("workers", "physics_threads", "episodes", "tasks")}


def row_key(doc: dict) -> str:
    """What the files of one row share (JSON): the policy record, its training record
    without the seed, the settings but the tasks (batch size included), seed mode and salt,
    insertbench and MuJoCo versions."""
    training = doc["policy"].get("training")
    policy, settings = ({k: v for k, v in doc[part].items() if k not in _NOT_IN_ROW_KEY[part]}
                        for part in ("policy", "settings"))
    settings.setdefault("batch_size", 1)  # absent in files written before batching
    return json.dumps({"policy": policy,
                       "training": None if training is None else {k: v for k, v in training.items() if k != "seed"},
                       "settings": settings, "seeds": doc["seeds"],
                       "insertbench_version": doc["insertbench_version"], "mujoco": doc["software"]["mujoco"]},
                      sort_keys=True)


@dataclass(frozen=True)
class Cell:
    """A row's result on one task and split (or pooled over the tasks: the average)."""

    successes: int
    episodes: int
    seed_range: tuple[float, float] | None = None  # min and max of the per-seed rates; None: one seed
    stale: bool = False  # measured on a task record that has changed since

    @property
    def rate(self) -> float:
        return self.successes / self.episodes

    @property
    def ci95(self) -> tuple[float, float]:
        return wilson_interval(self.successes, self.episodes)


def _cells(v: Verdict) -> dict:
    return {(r["env_id"], r["split"]): r for r in v.doc["summary"]}


def _preference(v: Verdict, task: str) -> tuple:
    """Which of a row's files holding a cell supplies it (the least): fresh before stale, a
    stale one newest first, then by name."""
    stale = not v.fresh(task)
    return (stale, -datetime.fromisoformat(v.doc["created"]).timestamp() if stale else 0.0, v.path.name)


@dataclass
class Row:
    """One row of the tables: the files of one method and settings (``row_key``), each cell
    of each training seed taken from one of them (``sources``)."""

    members: list[Verdict]
    ranked: bool = True
    sources: dict[tuple[str, str], dict[int | None, Verdict]] = field(init=False)

    def __post_init__(self):
        held: dict[tuple[str, str], dict[int | None, list[Verdict]]] = {}
        for v in self.members:
            for cell in _cells(v):
                held.setdefault(cell, {}).setdefault(_training_seed(v.doc), []).append(v)
        self.sources = {cell: {seed: min(vs, key=lambda v: _preference(v, cell[0])) for seed, vs in per_seed.items()}
                        for cell, per_seed in held.items()}

    @property
    def doc(self) -> dict:  # what the members share (row_key) is read from the first
        return self.members[0].doc

    @property
    def pooled(self) -> bool:
        return self.doc["policy"].get("training") is not None

    @property
    def seeds(self) -> list[int | None]:
        return sorted({_training_seed(v.doc) for v in self.members}, key=_seed_order)

    @property
    def stale(self) -> bool:
        return any(not v.fresh(task) for (task, _), per_seed in self.sources.items() for v in per_seed.values())

    @property
    def verified(self) -> bool:
        return all(v.verified for v in self.members)

    def _pool(self, counts: list[tuple[int, int]], stale: bool = False) -> Cell:
        rates = [k / n for k, n in counts]
        return Cell(sum(k for k, _ in counts), sum(n for _, n in counts),
                    (min(rates), max(rates)) if len(counts) > 1 else None, stale)

    def cell(self, task: str, split: str) -> Cell | None:
        """The seeds that hold the cell, pooled; None where none does."""
        per_seed = self.sources.get((task, split))
        if not per_seed:
            return None
        found = [_cells(v)[task, split] for v in per_seed.values()]
        return self._pool([(r["successes"], r["episodes"]) for r in found],
                          stale=any(not v.fresh(task) for v in per_seed.values()))

    def average(self, split: str) -> Cell | None:
        """Pooled over the six tasks (None unless every seed of the row holds every one),
        the per-seed range of each seed's own pooled rate."""
        tasks = list(registered_ids())
        per_seed = [[self.sources.get((t, split), {}).get(seed) for t in tasks] for seed in self.seeds]
        if not all(all(sources) for sources in per_seed):
            return None
        counts = [[_cells(v)[t, split] for v, t in zip(sources, tasks)] for sources in per_seed]
        return self._pool([(sum(r["successes"] for r in rows), sum(r["episodes"] for r in rows)) for rows in counts],
                          stale=any(not v.fresh(t) for sources in per_seed for v, t in zip(sources, tasks)))

    def supplied_by_others(self, v: Verdict) -> dict[str, list[str]]:
        """The cells ``v`` holds that the row takes from another file: that file's name -> tasks."""
        out: dict[str, list[str]] = {}
        seed = _training_seed(v.doc)
        for (task, split) in _cells(v):
            source = self.sources[task, split][seed]
            if source is not v and task not in out.get(source.path.name, []):
                out.setdefault(source.path.name, []).append(task)
        return out


def pool_rows(shown: list[Verdict], required_episodes: int = LEADERBOARD_EPISODES) -> list[Row]:
    """The rows of the shown (not rejected) files: the files of one ``row_key`` are one row
    (members by training seed, then name); a row with fewer than ``required_episodes`` in any
    cell is unranked."""
    groups: dict[str, list[Verdict]] = {}
    for v in shown:
        groups.setdefault(row_key(v.doc), []).append(v)
    rows = []
    for members in groups.values():
        members.sort(key=lambda v: (_seed_order(_training_seed(v.doc)), v.path.name))
        row = Row(members)
        row.ranked = all(row.cell(task, split).episodes >= required_episodes for task, split in row.sources)
        rows.append(row)
    return sorted(rows, key=_order)


def _labels(rows: list[Row]) -> list[str]:
    """Row labels: the policy id with its marks, the batch size when it is not 1 (batched
    sampling may change results in the last bits, so it is part of the row's settings),
    the number of training seeds pooled, and the files' names where two rows share a policy
    id (unless a single file's name is the id: file names are unique, so that row is still
    told apart); "(unranked)" and "(stale)" last."""
    ids = [r.doc["policy"]["id"] for r in rows]
    out = []
    for r in rows:
        policy, settings = r.doc["policy"], r.doc["settings"]
        marks = (PRIVILEGED_MARK if policy["privileged"] else "") + (VERIFIED_MARK if r.verified else "")
        label = f"`{policy['id']}`{' ' + marks if marks else ''}"
        if settings.get("batch_size", 1) > 1:  # absent in files written before batching
            label += f" (batch {settings['batch_size']})"
        if r.pooled:
            label += f" ({len(r.seeds)} training seed{'s' * (len(r.seeds) != 1)})"
        names = [m.path.stem for m in r.members]
        if ids.count(policy["id"]) > 1 and names != [policy["id"]]:
            label += f" ({', '.join(names)})"
        out.append(label + (" (unranked)" if not r.ranked else "") +
                   (" (stale)" if r.stale else ""))
    return out


def table(rows: list[Row], split: str) -> str:
    """The paper's table for one split: success % [95 % CI] per task, and the average; a
    pooled row gives the per-seed range after it."""
    tasks = list(registered_ids())
    lines = ["| Method | " + " | ".join(f"{i} {_task_label(t)}" for i, t in enumerate(tasks, 1)) + " | Average |",
             "|---|" + "---|" * (len(tasks) + 1)]
    for row, label in zip(rows, _labels(rows)):
        cells = [row.cell(t, split) for t in tasks] + [row.average(split)]
        lines.append(f"| {label} | " + " | ".join("—" if c is None else _fmt(c) for c in cells) + " |")
    run = {r.doc["policy"]["id"] for r in rows}
    for method in PAPER_METHODS:
        if method not in run:
            lines.append(f"| `{method}` |" + " — |" * (len(tasks) + 1))
    return "\n".join(lines)


def paper_table(split: str) -> str:
    """The paper's real-robot table for one split (10 trials per cell)."""
    n = len(registered_ids())
    lines = ["| Method (paper) | " + " | ".join(str(i) for i in range(1, n + 1)) + " | Average |",
             "|---|" + "---|" * (n + 1)]
    for method, rates in PAPER_RESULTS[split].items():
        lines.append(f"| {method} | " + " | ".join(f"{r:g}" for r in rates) + " |")
    return "\n".join(lines)


def _fmt(cell: Cell) -> str:
    lo, hi = cell.ci95
    text = f"{100 * cell.rate:.0f} [{100 * lo:.0f}, {100 * hi:.0f}]"
    if cell.seed_range is not None:
        text += f" ({100 * cell.seed_range[0]:.0f}–{100 * cell.seed_range[1]:.0f})"
    return text + (" (stale)" if cell.stale else "")


def _order(row: Row) -> tuple:
    cells = [row.cell(task, split) for task, split in row.sources if split == "id"]
    rate = sum(c.rate for c in cells) / len(cells) if cells else -1.0
    return (row.stale, not row.ranked, -rate, row.doc["policy"]["id"], row.members[0].path.name)


def _unranked(row: Row) -> tuple:
    return (row.stale, row.doc["policy"]["id"], row.members[0].path.name)


def render_readme(verdicts: list[Verdict], required_episodes: int, plot_name: str = PLOT_NAME,
                  ranked: bool = True) -> str:
    """The leaderboard's markdown; ``ranked=False``: the unranked view of a reproduction's
    results (rows by policy id, not by success; its own episode count per cell)."""
    rows = pool_rows([v for v in verdicts if v.status != "rejected"], required_episodes)
    if not ranked:
        rows = sorted(rows, key=_unranked)
    title = "# InsertBench leaderboard" if ranked else "# InsertBench results (unranked)"
    unranked = [] if ranked else [
        f"An unranked view of the results files beside this page (`insertbench reproduce`): rows in method order, "
        f"{required_episodes} episodes per task and split"
        + (" (the leaderboard's 100: the protocol)." if required_episodes == LEADERBOARD_EPISODES else
           f" where the leaderboard needs {LEADERBOARD_EPISODES}, so the intervals are wider than the "
           "leaderboard's and these rows are not leaderboard rows."), ""]
    out = [title, "",
           "<!-- Generated by `insertbench leaderboard` from leaderboard/results/*.json: do not edit. -->", "",
           *unranked,
           f"Tasks {_tasks_version()} (docs/env.md, Version history). "
           f"Success rate (%) over {required_episodes} episodes per task and split, with its Wilson 95 % interval "
           "in brackets; tasks numbered as in the paper (1 loosest ... 6 USB-C). Average: the pooled rate over the "
           "six tasks, with its interval. \"—\": not run. A method's files are one row: each cell from the "
           "file that holds it on the current task, so a rerun of the changed tasks replaces only those cells; "
           "\"(stale)\": a cell measured on a task that has changed since. Files of several training seeds: the "
           "rate and interval over their pooled episodes, then the range of the per-seed rates "
           f"(min–max) in parentheses; a row with fewer than {required_episodes} pooled episodes in a cell is "
           "unranked (listed after the ranked rows). "
           f"{PRIVILEGED_MARK} privileged (acts on the simulator's ground truth, not a fair comparison); "
           f"{VERIFIED_MARK} verified (rerun by a maintainer on salted seeds). Protocol and checks: "
           "[docs/harness.md](../docs/harness.md).", ""]
    for split, title in TABLE_SPLITS:
        out += [f"## {title}", "", table(rows, split), ""]
    out += ["## The paper's results, for reference", "",
            "Sun et al., Tables I and II: success % over 10 trials per task on the real robot (an interval of "
            "about ±30 points), FoundationPose poses; not validated or ranked with the rows above.", ""]
    for split, title in TABLE_SPLITS:
        out += [f"{title}:", "", paper_table(split), ""]
    out += [f"![success against clearance]({plot_name})", "", "## Files", "",
            "| file | status | policy | training seed | seeds | insertbench | notes |", "|---|---|---|---|---|---|---|"]
    supplied = {id(v): row.supplied_by_others(v) for row in rows for v in row.members}
    for v in sorted(verdicts, key=lambda v: v.path.name):
        reasons = v.reasons + [f"its {', '.join(_task_label(t) for t in tasks)} cells are taken from {name}"
                               for name, tasks in supplied.get(id(v), {}).items()]
        d = v.doc if isinstance(v.doc, dict) else {}
        policy = d.get("policy", {}).get("id", "?") if isinstance(d.get("policy"), dict) else "?"
        seeds = d.get("seeds", {}).get("mode", "?") if isinstance(d.get("seeds"), dict) else "?"
        status = v.status + (", verified" if v.verified else "")
        notes = "; ".join(reasons).replace("|", "\\|").replace("\n", " ") or "—"
        version = d.get("insertbench_version", "?")
        training = d.get("policy", {}).get("training") if isinstance(d.get("policy"), dict) else None
        seed = training.get("seed", "?") if isinstance(training, dict) else "—"
        out.append(f"| `{v.path.name}` | {status} | `{policy}` | {seed} | {seeds} | {version} | {notes} |")
    if not verdicts:
        out.append("| (none) | | | | | | |")
    return "\n".join(out) + "\n"


def render_plot(verdicts: list[Verdict], path: Path, required_episodes: int = LEADERBOARD_EPISODES) -> None:
    """Success (%) against total clearance (log axis), one line per row of the tables, per split."""
    try:
        import matplotlib
    except ImportError:
        raise ImportError("the leaderboard's plot needs matplotlib: pip install 'insertbench[leaderboard]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = pool_rows([v for v in verdicts if v.status != "rejected"], required_episodes)
    clearance = {t: f["clearance_mm"] for t, f in results.task_fingerprints(registered_ids()).items()}
    tasks_note = ", ".join(f"{i}: {clearance[t]:g}" for i, t in enumerate(registered_ids(), 1))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True, constrained_layout=True)
    for ax, (split, title) in zip(axes, TABLE_SPLITS):
        for row, label in zip(rows, _labels(rows)):
            tasks = sorted((t for t in clearance if row.cell(t, split) is not None), key=clearance.get)
            if not tasks:
                continue
            cells = [row.cell(t, split) for t in tasks]
            x = [clearance[t] for t in tasks]
            y = [100 * c.rate for c in cells]
            err = [[100 * (c.rate - c.ci95[0]) for c in cells], [100 * (c.ci95[1] - c.rate) for c in cells]]
            ax.errorbar(x, y, yerr=err, marker="o", capsize=3, label=label.replace("`", ""))
        ax.set_xscale("log")
        ax.set_xlim(min(clearance.values()) / 1.5, max(clearance.values()) * 1.5)  # the tasks' span, rows or not
        ax.set_xlabel(f"total clearance (mm); tasks {tasks_note}", fontsize=8)
        ax.set_title(title.replace("`", ""))
        ax.set_ylim(-5, 105)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("success (%), 95 % interval")
    if rows:
        axes[1].legend(fontsize=8, loc="lower right")
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def build(results_dir="leaderboard/results", out_dir="leaderboard", required_episodes: int | None = None,
          salt: str | None = None, ranked: bool = True) -> Report:
    """Check every ``*.json`` in ``results_dir`` and write the README and the plot to
    ``out_dir``. The salt defaults to ``INSERTBENCH_SEED_SALT`` (unset: salted files are
    shown unverified). ``ranked=False``: the unranked view (``render_readme``)."""
    results_dir, out_dir = Path(results_dir), Path(out_dir)
    if not results_dir.is_dir():
        raise FileNotFoundError(f"no results folder {results_dir}")
    required = LEADERBOARD_EPISODES if required_episodes is None else required_episodes
    salt = salt if salt is not None else (os.environ.get(SALT_ENV) or None)
    current = current_state()
    verdicts = []
    for path in sorted(results_dir.glob("*.json")):
        try:
            doc = results.load(path)
        except (OSError, ValueError) as exc:
            verdicts.append(Verdict(path).reject(f"not readable as JSON: {exc}"))
            continue
        if not isinstance(doc, dict):
            verdicts.append(Verdict(path).reject("not a results object"))
            continue
        verdicts.append(check(doc, path, current, required, salt))
    _reject_copies(verdicts)
    _reject_repeated_cells(verdicts)
    out_dir.mkdir(parents=True, exist_ok=True)
    readme, plot = out_dir / README_NAME, out_dir / PLOT_NAME
    render_plot(verdicts, plot, required)
    readme.write_text(render_readme(verdicts, required, PLOT_NAME, ranked=ranked))
    return Report(verdicts, readme, plot)
