"""What the imitation trainers' commands share (``insertbench train posedp|spot|rpdp|rpdp-cat|act``,
policies/cli.py, policies/rpdp_cli.py and policies/act/cli.py): reading the dataset, the training config and
paths from the command line, and the ``training`` record a checkpoint keeps. No torch."""

from __future__ import annotations

import re
import sys
from pathlib import Path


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


def add_run_options(p) -> None:
    """The options of every imitation training: threads, output, resuming, progress."""
    p.add_argument("--threads", type=int, default=1,
                   help="torch threads: one cannot oversubscribe a shared machine, and runs on one are "
                        "bit-identical (docs/policies.md)")
    p.add_argument("--out", default=None, help="checkpoint path (.safetensors); default checkpoints/NAME.safetensors")
    p.add_argument("--resume", action="store_true",
                   help="continue the killed run whose state (OUT.train-state.pt, written every 200 steps) is there")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def set_torch_threads(threads: int):
    """Torch on ``threads`` threads (SystemExit below 1 or without torch); -> the torch module."""
    try:
        import torch
    except ImportError as e:
        raise SystemExit(f"this needs the policy extra ({e}): pip install 'insertbench[policy]'") from e

    if threads < 1:
        raise SystemExit(f"--threads must be >= 1, got {threads}")
    torch.set_num_threads(threads)
    return torch


def training_run(args, n_samples) -> tuple:
    """(TrainConfig, checkpoint path, training-state path) of the command line; ``--epochs``
    counts over ``n_samples()`` pairs. Without ``--resume`` an old state is removed (a fresh run)."""
    from insertbench.policies.posedp.config import TrainConfig
    from insertbench.policies.posedp.train import steps_for_epochs

    steps = args.steps if args.epochs is None else steps_for_epochs(args.epochs, n_samples(), args.batch_size)
    tc = TrainConfig(steps=steps, batch_size=args.batch_size, lr=args.lr, seed=args.seed)
    return (tc, *run_paths(args))


def run_paths(args) -> tuple[Path, Path]:
    """(checkpoint path, training-state path) of the command line; without ``--resume`` an
    old state is removed (a fresh run)."""
    out = Path(args.out) if args.out else default_checkpoint_path(args.policy, args.dataset, args.size, args.seed)
    state = out.with_suffix(".train-state.pt")
    if state.exists() and not args.resume:
        state.unlink()
    return out, state


def training_record(args, tc, result, env_id: str, n_demos: int, threads: int, **extra) -> dict:
    """What a checkpoint's ``training`` records of the run (``extra``: a policy's own fields)."""
    return {**tc.to_dict(), "policy": args.policy, "size": args.size, **extra, "dataset": args.dataset,
            "env_id": env_id, "n_demos": n_demos, "n_samples": result.n_samples,
            "epochs": tc.steps * tc.batch_size / result.n_samples, "seconds": round(result.seconds, 1),
            "torch_threads": threads, "final_loss": float(result.losses[-min(100, tc.steps):].mean())}


def report_training(args, training: dict, out: Path) -> None:
    print(f"{args.policy} ({args.size}): {training['steps']} steps ({training['epochs']:.0f} epochs) in "
          f"{training['seconds']:.0f} s, final loss {training['final_loss']:.5f} -> {out}", file=sys.stderr)
