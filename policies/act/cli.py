"""``insertbench train act``: ACT on a demo dataset recorded with ``--obs images``
(registered by insertbench.policies.cli; torch is imported only when a training runs)."""

from __future__ import annotations

import argparse
import sys

from insertbench.policies.training_runs import (add_run_options, load_dataset_demos, run_paths, set_torch_threads,
                                                training_record)


def add_parser(trainers) -> None:
    p = trainers.add_parser("act", help="ACT (front + wrist images, CVAE transformer) on a demo dataset",
                            description="Train ACT (docs/policies.md); writes FILE.safetensors and FILE.json.",
                            formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--dataset", required=True,
                   help="demo dataset recorded with --obs images: a Minari id (e.g. "
                        "insertbench/usbc/scripted-images-n50-v1), folder or file")
    p.add_argument("--steps", type=int, default=14000,
                   help="optimiser steps (ACT's 2000 epochs of one random step per episode of 50, batch 8)")
    p.add_argument("--epochs", type=float, default=None, help="train this many epochs instead of --steps")
    p.add_argument("--size", choices=("cpu", "paper"), default="cpu", help="network size (docs/policies.md)")
    p.add_argument("--chunk-size", type=int, default=60, help="k: actions per chunk (60 = 2 s at 30 Hz)")
    p.add_argument("--kl-weight", type=float, default=10.0, help="beta of the CVAE's KL term (ACT: 10)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--batch-size", type=int, default=8, help="ACT: 8")
    p.add_argument("--lr", type=float, default=1e-5, help="AdamW learning rate (ACT: 1e-5)")
    add_run_options(p)
    p.set_defaults(func=cmd_train_act)


def cmd_train_act(args) -> int:
    try:
        from insertbench.policies.act.checkpoint import save_act_checkpoint
        from insertbench.policies.act.config import ACTConfig, ACTTrainConfig
        from insertbench.policies.act.train import train_act
        from insertbench.policies.posedp.train import steps_for_epochs
    except ImportError as e:
        raise SystemExit(f"training needs the policy extra ({e}): pip install 'insertbench[policy]'") from e
    torch = set_torch_threads(args.threads)
    demos, env_id = load_dataset_demos(args.dataset)
    try:
        config = ACTConfig.for_size(args.size, chunk_size=args.chunk_size)
        steps = args.steps
        if args.epochs is not None:
            steps = steps_for_epochs(args.epochs, sum(d.n_steps for d in demos), args.batch_size)
        tc = ACTTrainConfig(steps=steps, batch_size=args.batch_size, lr=args.lr, kl_weight=args.kl_weight,
                            seed=args.seed)
    except ValueError as e:
        raise SystemExit(str(e)) from None
    out, state = run_paths(args)
    print(f"train act: {torch.get_num_threads()} torch thread(s), {len(demos)} demos", file=sys.stderr)
    try:
        result = train_act(demos, config, tc, progress=not args.quiet, desc=f"train act ({args.size})",
                           state_path=state)
    except ValueError as e:
        raise SystemExit(str(e)) from e
    training = training_record(args, tc, result, env_id, len(demos), torch.get_num_threads())
    save_act_checkpoint(out, result.model, result.normalizers, training)
    state.unlink(missing_ok=True)
    print(f"act ({args.size}): {steps} steps ({training['epochs']:.1f} epochs) in {result.seconds:.0f} s, "
          f"final loss {training['final_loss']:.4f} -> {out}", file=sys.stderr)
    return 0
