"""Success rates with Wilson 95 % intervals, per task and split, from episode records."""

from __future__ import annotations

import collections
import math

Z95 = 1.959963984540054  # two-sided 95 % normal quantile


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % by default). It stays inside
    [0, 1] and is not degenerate at 0 or n successes, unlike the normal approximation."""
    if n < 0 or not 0 <= successes <= max(n, 0):
        raise ValueError(f"need 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At 0 (or n) successes the bound is 0 (1) exactly; centre -/+ half misses it by rounding.
    lower = 0.0 if successes == 0 else max(0.0, centre - half)
    upper = 1.0 if successes == n else min(1.0, centre + half)
    return (lower, upper)


def summarise(episodes: list[dict], tasks: list[str], splits: list[str]) -> list[dict]:
    """One row per (task, split) that has episodes, in the order of ``tasks`` then ``splits``:
    episodes, successes, success rate, its Wilson 95 % interval, mean simulated time to
    success (over the successes) and the count of each failure class."""
    groups = collections.defaultdict(list)
    for e in episodes:
        groups[(e["env_id"], e["split"])].append(e)
    rows = []
    for task in tasks:
        for split in splits:
            es = groups.get((task, split))
            if not es:
                continue
            k, n = sum(bool(e["success"]) for e in es), len(es)
            times = [e["success_time_s"] for e in es if e["success"]]
            fails = collections.Counter(e["failure_class"] for e in es if not e["success"])
            lo, hi = wilson_interval(k, n)
            rows.append({"env_id": task, "split": split, "episodes": n, "successes": k,
                         "success_rate": k / n, "ci95": [lo, hi],
                         "mean_success_time_s": sum(times) / len(times) if times else None,
                         "failures": dict(sorted(fails.items()))})
    return rows


def time_left(episodes: list[dict], settings: dict) -> tuple[float, list[str], list[str]]:
    """What a running evaluation has left, from its finished ``episodes`` (first records):
    the wall seconds of the remaining episodes of the tasks it has started, at each task's
    mean ``wall_s`` so far, divided among its workers; the started tasks; the tasks with
    no finished episode yet (no estimate: tasks differ many-fold in cost)."""
    walls = collections.defaultdict(list)
    for e in episodes:
        walls[e["env_id"]].append(e["wall_s"])
    per_task = len(settings["splits"]) * settings["episodes"]
    seconds = sum((per_task - len(w)) * sum(w) / len(w) for w in walls.values())
    started = [t for t in settings["tasks"] if t in walls]
    return seconds / settings["workers"], started, [t for t in settings["tasks"] if t not in walls]
