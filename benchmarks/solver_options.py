"""The same harness episodes under other MuJoCo solver options (prints numbers; no pass/fail):
what an option would save in CPU time, and what it would change in the outcome, before
anyone proposes it for a new task version.

Each episode runs through the harness's loop (``run_episode``) on a public seed, with the
env made as the harness makes it: once with the task's own options, then once per variant.
A variant's options are set on the env's compiled model, where MuJoCo reads them at every
step. Each run prints one JSON line: CPU seconds, success and failure class, final depth,
the deepest bore-wall penetration against the per-side gap, and the grasp slip. A table
per task follows: successes, CPU time against the task's own options, how many outcomes
(success, failure class) differ from them, and the deepest wall penetration.

    python benchmarks/solver_options.py --policy scripted --tasks MetalPart-0.01mm-v1 --episodes 5 --variant cone=pyramidal
    python benchmarks/solver_options.py --policy pose-servo --tasks MetalPart-0.01mm-v1 --indices 0,1 \\
        --variant cone=pyramidal --variant tolerance=1e-8
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco

import insertbench  # noqa: F401  (registers the ids)
from insertbench.harness.episode import EpisodeJob, run_episode
from insertbench.harness.protocol import check_policy, is_privileged, make_env
from insertbench.harness.reference import EXPERT_REFERENCES as POLICIES
from insertbench.tasks import resolve_tasks

CONES = {"pyramidal": int(mujoco.mjtCone.mjCONE_PYRAMIDAL), "elliptic": int(mujoco.mjtCone.mjCONE_ELLIPTIC)}
OPTIONS = {"cone": CONES.__getitem__, "tolerance": float, "impratio": float, "iterations": int,
           "ls_iterations": int}
COMPARED = ("success", "failure_class", "final_depth_mm", "max_wall_penetration_um", "grasp_slip_mm")


def parse_variant(text: str) -> dict:
    """``key=value,...`` of mjOption fields (an argparse type), the values as written."""
    out = {}
    for item in text.split(","):
        key, sep, value = item.partition("=")
        if not sep or key not in OPTIONS:
            raise argparse.ArgumentTypeError(f"want key=value with key in {sorted(OPTIONS)}, got {item!r}")
        try:
            OPTIONS[key](value)
        except (KeyError, ValueError):
            raise argparse.ArgumentTypeError(f"bad value for {key}: {value!r}") from None
        out[key] = value
    return out


def run(policy_name: str, env_id: str, split: str, index: int, options: dict) -> dict:
    """One harness episode with ``options`` set on the model; its record and CPU seconds."""
    policy = POLICIES[policy_name]()
    observations = check_policy(policy)
    env = make_env(env_id, policy)
    try:
        values = {key: OPTIONS[key](text) for key, text in options.items()}
        for key, value in values.items():
            setattr(env.unwrapped.model.opt, key, value)
        start = time.process_time()
        record = run_episode(env, policy, EpisodeJob.of(env_id, split, index), observations, is_privileged(policy))
        cpu = time.process_time() - start
        assert all(getattr(env.unwrapped.model.opt, k) == v for k, v in values.items()), "options were reset"
        gap_um = env.unwrapped.monitor.wall_threshold_m * 1e6
    finally:
        env.close()
    return {"task": env_id.removeprefix("InsertBench/"), "index": index, "options": options or "task's own",
            "cpu_s": round(cpu, 1), **{k: record[k] for k in COMPARED}, "gap_um": round(gap_um, 1),
            "sim_s": round(record["sim_time_s"], 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", choices=sorted(POLICIES), default="scripted")
    parser.add_argument("--tasks", default="MetalPart-0.01mm-v1")
    parser.add_argument("--split", default="id", choices=("id", "ood"))
    parser.add_argument("--episodes", type=int, default=3, help="episodes 0 .. n-1 of the split")
    parser.add_argument("--indices", default=None, help="episode indices instead, comma-separated")
    parser.add_argument("--variant", type=parse_variant, action="append", required=True,
                        help="mjOption fields to set, key=value,... (repeatable: one variant each)")
    args = parser.parse_args()
    indices = [int(i) for i in args.indices.split(",")] if args.indices else list(range(args.episodes))
    variants = [{}, *args.variant]
    for env_id in resolve_tasks(args.tasks):
        rows = {i: [] for i in range(len(variants))}
        for index in indices:
            for v, options in enumerate(variants):
                row = run(args.policy, env_id, args.split, index, options)
                rows[v].append(row)
                print(json.dumps(row), flush=True)
        base_cpu = sum(r["cpu_s"] for r in rows[0])
        print(f"{env_id}, {args.policy}, {args.split} {indices}:")
        for v, options in enumerate(variants):
            cpu = sum(r["cpu_s"] for r in rows[v])
            differ = sum((r["success"], r["failure_class"]) != (b["success"], b["failure_class"])
                         for r, b in zip(rows[v], rows[0]))
            wall = max(r["max_wall_penetration_um"] for r in rows[v])
            print(f"  {json.dumps(options) if options else 'task options':32s} success {sum(r['success'] for r in rows[v])}"
                  f"/{len(indices)}, CPU {cpu:7.1f} s ({cpu / base_cpu:4.2f}x), outcomes differing {differ}, "
                  f"deepest wall {wall:.2f} um (gap {rows[v][0]['gap_um']} um)")


if __name__ == "__main__":
    main()
