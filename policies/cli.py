"""``insertbench train posedp|spot|rise|sac|ppo``: the subcommand, found by insertbench/cli.py through the
``insertbench.commands`` entry point (pyproject.toml).

Torch is imported only when a training runs, so ``insertbench`` works without the
``policy`` extra. ``sac`` and ``ppo`` are insertbench.baselines.rl's (the ``rl`` extra).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from insertbench.baselines.rl import cli as rl_cli

# The policy name on the command line -> the pose encoder it trains
# (insertbench.baselines.spot.ENCODER for spot; written out here so that registering the
# command imports no torch).
TRAINABLE = {"posedp": "disentangled", "spot": "mlp"}
# The RISE-like baseline (insertbench.policies.rise): point clouds instead of poses.
RISE_HELP = "the RISE-like baseline (point-cloud encoder) on a demo dataset recorded with --obs pose+pointcloud"


def add_parsers(subparsers) -> None:
    train = subparsers.add_parser("train", help="train PoseDP, the SPOT-style or the RISE-like baseline on a demo dataset, "
                                                "or SAC or PPO on a task")
    trainers = train.add_subparsers(dest="policy", required=True, metavar="{posedp,spot,rise,sac,ppo}")
    for policy in sorted(TRAINABLE):
        _add_imitation_parser(trainers, policy, f"{policy} ({TRAINABLE[policy]} pose encoder) on a demo dataset")
    _add_imitation_parser(trainers, "rise", RISE_HELP)
    rl_cli.add_parsers(trainers)  # sac, ppo: insertbench.baselines.rl


def _add_imitation_parser(trainers, policy: str, help: str) -> None:
    p = trainers.add_parser(policy, help=help,
                            description="Train a diffusion policy; writes FILE.safetensors and FILE.json.",
                            formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--dataset", required=True,
                   help="demo dataset: a Minari id (insertbench demos, e.g. insertbench/usbc/scripted-v1), folder or file")
    p.add_argument("--steps", type=int, default=3000, help="optimiser steps")
    p.add_argument("--epochs", type=float, default=None,
                   help="train this many epochs instead of --steps (the paper: 2000, about 10 h on a CPU)")
    p.add_argument("--size", choices=("cpu", "paper"), default="cpu", help="network size (docs/policies.md)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--batch-size", type=int, default=80)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--n-action-steps", type=int, default=8, help="steps of each chunk executed (receding horizon)")
    p.add_argument("--threads", type=int, default=1,
                   help="torch threads: one cannot oversubscribe a shared machine, and runs on one are "
                        "bit-identical (docs/policies.md)")
    p.add_argument("--out", default=None, help="checkpoint path (.safetensors); default checkpoints/NAME.safetensors")
    p.add_argument("--resume", action="store_true",
                   help="continue the killed run whose state (OUT.train-state.pt, written every 200 steps) is there")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_train)


def default_checkpoint_path(policy: str, dataset: str, size: str, seed: int) -> Path:
    slug = re.sub(r"[^A-Za-z0-9.]+", "_", dataset).strip("_")
    return Path("checkpoints") / f"{policy}_{slug}_{size}_s{seed}.safetensors"


def load_dataset_demos(dataset: str) -> tuple[list, str]:
    """(the demonstrations, the task they were recorded on)."""
    try:
        from insertbench.demos import load_demos, load_metadata

        demos = load_demos(dataset)
        env_id = load_metadata(dataset)["generator"]["env_id"]
    except ImportError as e:
        raise SystemExit(f"reading demo datasets needs the demos extra ({e}): pip install 'insertbench[demos]'") from e
    except (FileNotFoundError, ValueError) as e:
        raise SystemExit(str(e)) from e
    if not demos:
        raise SystemExit(f"dataset {dataset!r} holds no demonstrations")
    return demos, env_id


def cmd_train(args) -> int:
    try:
        import torch

        from insertbench.policies.posedp.config import TrainConfig
        from insertbench.policies.posedp.train import steps_for_epochs
    except ImportError as e:
        raise SystemExit(f"training needs the policy extra ({e}): pip install 'insertbench[policy]'") from e
    if args.threads < 1:
        raise SystemExit(f"--threads must be >= 1, got {args.threads}")
    torch.set_num_threads(args.threads)
    print(f"train {args.policy}: {torch.get_num_threads()} torch thread{'s' * (torch.get_num_threads() != 1)}",
          file=sys.stderr)
    demos, env_id = load_dataset_demos(args.dataset)
    try:
        config, train, save_checkpoint = _trainer(args.policy, args.size, args.n_action_steps)
    except ImportError as e:
        raise SystemExit(f"training needs the policy extra ({e}): pip install 'insertbench[policy]'") from e
    steps = args.steps
    if args.epochs is not None:
        n_samples = sum(demo.n_steps for demo in demos)  # one training pair per demonstrated step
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
