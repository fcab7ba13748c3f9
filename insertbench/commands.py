"""Every ``insertbench`` subcommand but ``reproduce``: the core's (eval, leaderboard, demos,
plot, assets) and those other packages add through the entry-point group
``insertbench.commands`` (name -> ``"module:add_parsers"`` in a pyproject.toml; today
``train`` and ``pretrain`` from insertbench.policies, which import torch only when they run,
and which may extend a core command: ``plot gates``).

``command_parser()`` parses them: what ``insertbench reproduce`` checks its recipes' training
and pre-stage commands against before a run. ``reproduce`` itself is left out, so that the
reproduction can use this without importing the command line it is part of (insertbench.cli)."""

from __future__ import annotations

import argparse
from importlib.metadata import entry_points

from insertbench.demos import cli as demos_cli
from insertbench.geometry import assets_cli
from insertbench.harness import cli as harness_cli

COMMAND_GROUP = "insertbench.commands"


def add_parsers(sub) -> None:
    """Add the subcommands to ``sub`` (an argparse subparsers action)."""
    harness_cli.add_parsers(sub)  # eval, leaderboard
    demos_cli.add_parsers(sub)  # demos, plot
    assets_cli.add_parser(sub)  # assets build|check
    for command in entry_points(group=COMMAND_GROUP):  # train, pretrain (after plot: they extend it)
        command.load()(sub)


def command_parser() -> argparse.ArgumentParser:
    """``insertbench`` with every subcommand but ``reproduce``."""
    parser = argparse.ArgumentParser(prog="insertbench")
    add_parsers(parser.add_subparsers(dest="command", required=True))
    return parser
