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
from importlib.metadata import entry_points

import insertbench  # noqa: F401  (registers the ids)
from insertbench.demos import cli as demos_cli
from insertbench.geometry import assets_cli
from insertbench.harness import cli as harness_cli
from insertbench.reproduce import cli as reproduce_cli

# More subcommands, from any installed package: name -> "module:add_parsers" (pyproject.toml).
COMMAND_GROUP = "insertbench.commands"


def build_parser() -> argparse.ArgumentParser:
    """The ``insertbench`` command line with every subcommand (insertbench reproduce checks
    its recipes' commands against it)."""
    parser = argparse.ArgumentParser(prog="insertbench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    harness_cli.add_parsers(sub)  # eval, leaderboard
    demos_cli.add_parsers(sub)  # demos, plot
    assets_cli.add_parser(sub)  # assets build|check
    reproduce_cli.add_parsers(sub)  # reproduce
    for command in entry_points(group=COMMAND_GROUP):  # train posedp|spot (torch only when it runs)
        command.load()(sub)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
