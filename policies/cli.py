"""``insertbench train posedp|spot|act|sac|ppo``: the subcommand, found by insertbench/cli.py through the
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
from insertbench.policies.act import cli as act_cli
from insertbench.policies.training_data import (add_run_options, default_checkpoint_path, load_dataset_demos,
                                                set_torch_threads)

# The policy name on the command line -> the pose encoder it trains
# (insertbench.baselines.spot.ENCODER for spot; written out here so that registering the
# command imports no torch).
TRAINABLE = {"posedp": "disentangled", "spot": "mlp"}


def add_parsers(subparsers) -> None:
    train = subparsers.add_parser("train", help="train PoseDP, the SPOT-style baseline or ACT on a demo dataset, "
                                                "or SAC or PPO on a task")
    trainers = train.add_subparsers(dest="policy", required=True, metavar="{posedp,spot,act,sac,ppo}")
    for policy in sorted(TRAINABLE):
        _add_imitation_parser(trainers, policy)
    act_cli.add_parser(trainers)  # act: insertbench.policies.act
    rl_cli.add_parsers(trainers)  # sac, ppo: insertbench.baselines.rl


def _add_imitation_parser(trainers, policy: str) -> None:
    p = trainers.add_parser(policy, help=f"{policy} ({TRAINABLE[policy]} pose encoder) on a demo dataset",
                            description="Train a pose diffusion policy; writes FILE.safetensors and FILE.json.",
                            formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--dataset", required=True,
                   help="demo dataset: a Minari id (insertbench demos, e.g. insertbench/usbc/scripted-v1), folder or file")
    p.add_argument("--steps", type=int, default=3000, help="optimiser steps")
    p.add_argument("--epochs", type=float, default=None,
                   help="train this many epochs instead of --steps (the paper: 2000, about 10 h on a CPU)")
    p.add_argument("--size", choices=("cpu", "paper"), default="cpu", help="U-Net size (docs/policies.md)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--batch-size", type=int, default=80)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--n-action-steps", type=int, default=8, help="steps of each chunk executed (receding horizon)")
    add_run_options(p)
    p.set_defaults(func=cmd_train)


def cmd_train(args) -> int:
    try:
        from insertbench.policies.posedp.checkpoint import save_checkpoint
        from insertbench.policies.posedp.config import PoseDPConfig, TrainConfig
        from insertbench.policies.posedp.data import training_pairs
        from insertbench.policies.posedp.train import steps_for_epochs, train
    except ImportError as e:
        raise SystemExit(f"training needs the policy extra ({e}): pip install 'insertbench[policy]'") from e
    torch = set_torch_threads(args.threads)
    print(f"train {args.policy}: {torch.get_num_threads()} torch thread{'s' * (torch.get_num_threads() != 1)}",
          file=sys.stderr)
    demos, env_id = load_dataset_demos(args.dataset)
    config = PoseDPConfig.for_size(args.size, encoder=TRAINABLE[args.policy], n_action_steps=args.n_action_steps)
    steps = args.steps
    if args.epochs is not None:
        n_samples = training_pairs(demos, config.horizon)[0].shape[0]
        steps = steps_for_epochs(args.epochs, n_samples, args.batch_size)
    tc = TrainConfig(steps=steps, batch_size=args.batch_size, lr=args.lr, seed=args.seed)
    out = Path(args.out) if args.out else default_checkpoint_path(args.policy, args.dataset, args.size, args.seed)
    state = out.with_suffix(".train-state.pt")
    if state.exists() and not args.resume:
        state.unlink()  # a fresh run
    try:
        result = train(demos, config, tc, progress=not args.quiet, desc=f"train {args.policy} ({args.size})",
                       state_path=state)
    except ValueError as e:
        raise SystemExit(str(e)) from e
    training = {**tc.to_dict(), "policy": args.policy, "size": args.size, "dataset": args.dataset,
                "env_id": env_id,
                "n_demos": len(demos), "n_samples": result.n_samples, "epochs": steps * tc.batch_size / result.n_samples,
                "seconds": round(result.seconds, 1), "torch_threads": torch.get_num_threads(),
                "final_loss": float(result.losses[-min(100, steps):].mean())}
    save_checkpoint(out, result.model, result.normalizer, training)
    state.unlink(missing_ok=True)
    print(f"{args.policy} ({args.size}): {steps} steps ({training['epochs']:.0f} epochs) in {result.seconds:.0f} s, "
          f"final loss {training['final_loss']:.5f} -> {out}", file=sys.stderr)
    return 0
