"""The ``insertbench`` command.

    insertbench eval --policy scripted --tasks all --splits id,ood --episodes 3
    insertbench leaderboard
    insertbench demos --task USBC-v1 --n 10
    insertbench assets build|check
    insertbench reproduce --profile quick
    insertbench train posedp|spot   (a command found through an entry point)
"""

from __future__ import annotations

import argparse
import sys

import insertbench  # noqa: F401  (registers the ids)
from insertbench import commands
from insertbench.parent_watch import exit_with_launcher
from insertbench.reproduce import cli as reproduce_cli


def build_parser() -> argparse.ArgumentParser:
    """The ``insertbench`` command line with every subcommand."""
    parser = argparse.ArgumentParser(prog="insertbench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    commands.add_parsers(sub)  # eval, leaderboard, demos, plot, assets, and other packages' train, pretrain
    reproduce_cli.add_parsers(sub)  # reproduce
    return parser


def main(argv=None) -> int:
    exit_with_launcher()  # a command of a reproduction ends with it (insertbench.parent_watch)
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
