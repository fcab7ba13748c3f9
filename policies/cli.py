"""``insertbench train posedp|spot|rpdp|rpdp-cat|act|rise|sac|ppo`` and ``insertbench pretrain rgbd-encoder``: the subcommands, found by insertbench/cli.py through the
``insertbench.commands`` entry point (pyproject.toml).

Torch is imported only when a training runs, so ``insertbench`` works without the
``policy`` extra. ``act`` is insertbench.policies.act's; ``sac`` and ``ppo`` are
insertbench.baselines.rl's (the ``rl`` extra).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from insertbench.baselines.rl import cli as rl_cli
from insertbench.policies import rpdp_cli
from insertbench.policies.act import cli as act_cli
from insertbench.policies.training_runs import (add_run_options, load_dataset_demos, report_training, set_torch_threads,
                                                training_record, training_run)

# The policy name on the command line -> the pose encoder it trains
# (insertbench.baselines.spot.ENCODER for spot; written out here so that registering the
# command imports no torch).
TRAINABLE = {"posedp": "disentangled", "spot": "mlp"}
# RPDP's names -> their fusion (insertbench.policies.rpdp.config.FUSIONS).
RPDP_FUSIONS = {"rpdp": "prgf", "rpdp-cat": "cat"}
# The RISE-like baseline (insertbench.policies.rise): point clouds instead of poses.
RISE_HELP = "the RISE-like baseline (point-cloud encoder) on a demo dataset recorded with --obs pose+pointcloud"


def add_parsers(subparsers) -> None:
    train = subparsers.add_parser("train", help="train PoseDP, the SPOT-style baseline, RPDP, ACT or the RISE-like "
                                                "baseline on a demo dataset, or SAC or PPO on a task")
    trainers = train.add_subparsers(dest="policy", required=True,
                                    metavar="{posedp,spot,rpdp,rpdp-cat,act,rise,sac,ppo}")
    for policy in sorted(TRAINABLE):
        _add_imitation_parser(trainers, policy, f"{policy} ({TRAINABLE[policy]} pose encoder) on a demo dataset")
    for policy, fusion in RPDP_FUSIONS.items():
        p = _add_imitation_parser(trainers, policy, f"{policy} ({fusion} fusion of pose and RGBD) on a pose+rgbd "
                                                    "demo dataset", func=rpdp_cli.cmd_train)
        rpdp_cli.add_train_arguments(p)
    act_cli.add_parser(trainers)  # act: insertbench.policies.act
    _add_imitation_parser(trainers, "rise", RISE_HELP)
    rl_cli.add_parsers(trainers)  # sac, ppo: insertbench.baselines.rl
    rpdp_cli.add_pretrain_parser(subparsers)  # pretrain rgbd-encoder
    rpdp_cli.add_plot_parser(subparsers)  # plot gates


def _add_imitation_parser(trainers, policy: str, help: str, func=None) -> argparse.ArgumentParser:
    p = trainers.add_parser(policy, help=help,
                            description="Train a diffusion policy; writes FILE.safetensors and FILE.json.",
                            formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--dataset", required=True,
                   help="demo dataset: a Minari id (insertbench demos, e.g. insertbench/usbc/scripted-v1), folder or file")
    p.add_argument("--steps", type=int, default=3000, help="optimiser steps")
    p.add_argument("--epochs", type=float, default=None,
                   help="train this many epochs instead of --steps (the paper: 2000, about 10 h on a CPU)")
    p.add_argument("--size", choices=("cpu", "paper"), default="cpu", help="model size (docs/policies.md)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--batch-size", type=int, default=80)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--n-action-steps", type=int, default=8, help="steps of each chunk executed (receding horizon)")
    add_run_options(p)
    p.set_defaults(func=func or cmd_train)
    return p


def cmd_train(args) -> int:
    try:
        from insertbench.policies.posedp.data import training_pairs
    except ImportError as e:
        raise SystemExit(f"training needs the policy extra ({e}): pip install 'insertbench[policy]'") from e
    torch = set_torch_threads(args.threads)
    print(f"train {args.policy}: {torch.get_num_threads()} torch thread{'s' * (torch.get_num_threads() != 1)}",
          file=sys.stderr)
    demos, env_id = load_dataset_demos(args.dataset)
    try:
        config, train, save_checkpoint = _trainer(args.policy, args.size, args.n_action_steps)
    except ImportError as e:
        raise SystemExit(f"training needs the policy extra ({e}): pip install 'insertbench[policy]'") from e
    # --epochs counts training pairs: PoseDP's, or one per demonstrated step (RISE-like).
    n_samples = ((lambda: sum(demo.n_steps for demo in demos)) if args.policy == "rise"
                 else (lambda: training_pairs(demos, config.horizon)[0].shape[0]))
    tc, out, state = training_run(args, n_samples)
    try:
        result = train(demos, config, tc, progress=not args.quiet, desc=f"train {args.policy} ({args.size})",
                       state_path=state)
    except ValueError as e:
        raise SystemExit(str(e)) from e
    training = training_record(args, tc, result, env_id, len(demos), torch.get_num_threads())
    save_checkpoint(out, result.model, result.normalizer, training)
    state.unlink(missing_ok=True)
    report_training(args, training, out)
    return 0


def _trainer(policy: str, size: str, n_action_steps: int):
    """(model config, train function, save_checkpoint function) of ``policy``."""
    if policy == "rise":
        from insertbench.policies.rise.checkpoint import save_checkpoint
        from insertbench.policies.rise.config import RiseConfig
        from insertbench.policies.rise.train import train

        return RiseConfig.for_size(size, n_action_steps=n_action_steps), train, save_checkpoint
    from insertbench.policies.posedp.checkpoint import save_checkpoint
    from insertbench.policies.posedp.config import PoseDPConfig
    from insertbench.policies.posedp.train import train

    return PoseDPConfig.for_size(size, encoder=TRAINABLE[policy], n_action_steps=n_action_steps), train, save_checkpoint
