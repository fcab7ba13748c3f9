"""The ``insertbench`` command.

    insertbench eval --policy scripted --tasks all --split id --episodes 3
    insertbench assets build|check
"""

from __future__ import annotations

import argparse
import json
import sys

import gymnasium as gym
from tqdm import tqdm

import insertbench  # noqa: F401  (registers the ids)
from insertbench.geometry import assets_cli
from insertbench.rollout import POLICIES, run_episode, summarise
from insertbench.tasks import SPLITS, registered_ids

def resolve_tasks(spec: str) -> list[str]:
    """'all', or comma-separated ids, full ('InsertBench/MetalPart-0.01mm-v0') or short
    ('MetalPart-0.01mm-v0')."""
    known = list(registered_ids())  # the paper's order of difficulty
    if spec == "all":
        return known
    out = []
    for name in spec.split(","):
        full = name if name.startswith("InsertBench/") else f"InsertBench/{name}"
        if full not in known:
            raise SystemExit(f"unknown task {name!r}; known: {', '.join(known)} or 'all'")
        out.append(full)
    return out


def cmd_eval(args) -> int:
    if args.policy not in POLICIES:
        raise SystemExit(f"unknown policy {args.policy!r}; available now: {', '.join(POLICIES)}")
    if args.episodes < 1:
        raise SystemExit("--episodes must be >= 1")
    splits = args.splits.split(",")
    for s in splits:
        if s not in SPLITS:
            raise SystemExit(f"unknown split {s!r}; expected a subset of {','.join(SPLITS)}")
    tasks = resolve_tasks(args.tasks)
    results = []
    jobs = [(t, s, seed) for t in tasks for s in splits for seed in range(args.seed, args.seed + args.episodes)]
    envs = {t: gym.make(t) for t in tasks}
    for task, split, seed in tqdm(jobs, desc=f"eval {args.policy}", unit="ep", disable=args.quiet):
        results.append(run_episode(envs[task], args.policy, seed, split))
    _print_table(results)
    if args.out:
        with open(args.out, "w") as f:
            json.dump([r.to_dict() for r in results], f, indent=1)
    return 0


def _print_table(results) -> None:
    print(f"{'task':34s} {'split':5s} {'success':>9s} {'95% CI':>13s} {'sim s':>6s}  failures")
    for row in summarise([r.to_dict() for r in results], by=("env_id", "split")):
        lo, hi = row["ci"]
        print(f"{row['env_id']:34s} {row['split']:5s} {row['successes']:>4d}/{row['n']:<4d} "
              f"[{lo:4.2f}, {hi:4.2f}] {row['mean_sim_time_s']:6.1f}  {row['failures']}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="insertbench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    ev = sub.add_parser("eval", help="run a policy on tasks and print a success table")
    ev.add_argument("--policy", default="scripted", help="built-in policy: scripted (privileged expert) or blind-push")
    ev.add_argument("--tasks", default="all", help="'all' or comma-separated ids")
    ev.add_argument("--splits", default="id", help="comma-separated: train,id,ood")
    ev.add_argument("--episodes", type=int, default=3, help="episodes per task and split")
    ev.add_argument("--seed", type=int, default=0, help="first seed")
    ev.add_argument("--out", default=None, help="write the episodes as JSON here")
    ev.add_argument("--quiet", action="store_true", help="no progress bar")
    ev.set_defaults(func=cmd_eval)
    assets_cli.add_parser(sub)  # insertbench assets build|check
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
