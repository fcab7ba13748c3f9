"""The ``insertbench`` command.

<<<<<<< HEAD
    insertbench eval --policy scripted --tasks all --splits id,ood --episodes 3
    insertbench leaderboard
=======
    insertbench eval --policy scripted --tasks all --split id --episodes 3
    insertbench assets build|check
>>>>>>> assets
"""

from __future__ import annotations

import argparse
import sys

import insertbench  # noqa: F401  (registers the ids)
<<<<<<< HEAD
from insertbench.demos import cli as demos_cli
from insertbench.harness import cli as harness_cli
from insertbench.tasks import registered_ids

=======
from insertbench.geometry import assets_cli
from insertbench.rollout import POLICIES, run_episode, summarise
from insertbench.tasks import SPLITS, registered_ids
>>>>>>> assets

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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="insertbench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
<<<<<<< HEAD
    harness_cli.add_parsers(sub)  # eval, leaderboard
    demos_cli.add_parsers(sub)  # demos, plot
=======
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
>>>>>>> assets
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
