"""``insertbench train rpdp|rpdp-cat`` (the options of ``train posedp`` plus the encoder's
pretraining) and ``insertbench pretrain rgbd-encoder``, registered by policies/cli.py.
Torch is imported only when a command runs."""

from __future__ import annotations

import sys
from pathlib import Path

from insertbench.policies.training_runs import set_torch_threads


def default_encoder_path(size: str) -> Path:
    """Where ``insertbench pretrain rgbd-encoder`` writes, and RPDP's training reads by default."""
    return Path("checkpoints") / f"rgbd-encoder_{size}.safetensors"


def add_train_arguments(p) -> None:
    p.add_argument("--pretrained", default=None,
                   help="the image encoder's pretrained weights (insertbench pretrain rgbd-encoder); "
                        "default checkpoints/rgbd-encoder_SIZE.safetensors")
    p.add_argument("--no-pretrain", action="store_true", help="train the image encoder from scratch")
    p.add_argument("--crop-size", type=int, default=None,
                   help="crop side in px (default: the size's, cpu 96, paper 320); the dataset's crops must match")


def add_pretrain_parser(subparsers) -> None:
    import argparse

    pre = subparsers.add_parser("pretrain", help="pretrain a policy part in simulation")
    what = pre.add_subparsers(dest="what", required=True)
    p = what.add_parser("rgbd-encoder", formatter_class=argparse.ArgumentDefaultsHelpFormatter,
                        help="RPDP's goal-conditioned RGBD encoder, on rendered (current, goal) pairs regressing "
                             "the true pose delta (in place of FoundationPose's RefineNet weights)")
    p.add_argument("--tasks", default="USBC-v1,MetalPart-0.08mm-v1",
                   help="'all', or comma-separated ids, full or without 'InsertBench/'")
    p.add_argument("--steps", type=int, default=2000, help="optimiser steps")
    p.add_argument("--pairs", type=int, default=256, help="(current, goal) pairs rendered per task")
    p.add_argument("--batch-size", type=int, default=32)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--size", choices=("cpu", "paper"), default="cpu")
    p.add_argument("--crop-size", type=int, default=None, help="default: the size's (cpu 96, paper 320)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--out", default=None, help="default checkpoints/rgbd-encoder_SIZE.safetensors")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_pretrain)


def add_plot_parser(subparsers) -> None:
    """``insertbench plot gates``, beside ``plot demos`` (insertbench.demos.cli)."""
    from insertbench.tasks import SPLITS

    g = subparsers.choices["plot"].subcommands.add_parser(
        "gates", help="RPDP's mean PRGF gate per chunk over one episode per task (the paper's Fig. 9)")
    g.add_argument("--checkpoint", required=True, help="an RPDP checkpoint folder (one per task) or file")
    g.add_argument("--tasks", default="USBC-v1,MetalPart-0.03mm-v1", help="comma-separated ids")
    g.add_argument("--split", default="id", choices=SPLITS)
    g.add_argument("--index", type=int, default=0, help="episode index in the split's public seeds")
    g.add_argument("--out", default="figures/gates.png", help="output PNG (and its numbers as .json beside it)")
    g.set_defaults(func=cmd_plot_gates)


def cmd_plot_gates(args) -> int:
    import json

    from insertbench.tasks import resolve_tasks

    try:
        from insertbench.policies.rpdp import make_policy
        from insertbench.policies.rpdp.gates import episode_gates, gates_figure
    except ImportError as e:
        raise SystemExit(f"plotting RPDP's gates needs the policy and plot extras ({e})") from None
    policy = make_policy(args.checkpoint)
    series = {task.removeprefix("InsertBench/"): episode_gates(policy, task, args.split, args.index)
              for task in resolve_tasks(args.tasks)}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    gates_figure(series).savefig(out, dpi=150)
    out.with_suffix(".json").write_text(json.dumps(series, indent=1) + "\n")
    print(f"gates of {', '.join(series)} -> {out}")
    return 0


def cmd_pretrain(args) -> int:
    set_torch_threads(args.threads)
    from insertbench.policies.rpdp.config import RPDPConfig
    from insertbench.policies.rpdp.pretrain import PretrainConfig, pretrain, save_encoder
    from insertbench.tasks import resolve_tasks

    try:
        config = RPDPConfig.for_size(args.size, crop_size=args.crop_size)
        pc = PretrainConfig(steps=args.steps, n_pairs=args.pairs, batch_size=args.batch_size, lr=args.lr,
                            seed=args.seed)
        tasks = resolve_tasks(args.tasks)
    except ValueError as e:
        raise SystemExit(str(e)) from None
    encoder, record = pretrain(tasks, config, pc, progress=not args.quiet)
    out = save_encoder(args.out or default_encoder_path(args.size), encoder, config, record)
    print(f"rgbd-encoder ({args.size}, {config.crop_size} px): {args.steps} steps in {record['seconds']:.0f} s "
          f"(+{record['render_seconds']:.0f} s rendering {record['n_samples']} pairs), loss {record['first_loss']:.4f} "
          f"-> {record['final_loss']:.4f} (the mean delta's: {record['mean_predictor_loss']:.4f}) -> {out}",
          file=sys.stderr)
    return 0


def cmd_train(args) -> int:
    torch = set_torch_threads(args.threads)
    import gymnasium as gym

    import insertbench  # noqa: F401  (registers the ids)
    from insertbench.policies.training_runs import load_dataset_demos, report_training, training_record, training_run
    from insertbench.policies.rpdp.checkpoint import save_checkpoint
    from insertbench.policies.rpdp.config import RPDPConfig
    from insertbench.policies.rpdp.train import train

    fusion = {"rpdp": "prgf", "rpdp-cat": "cat"}[args.policy]
    print(f"train {args.policy}: {torch.get_num_threads()} torch thread(s)", file=sys.stderr)
    try:
        config = RPDPConfig.for_size(args.size, fusion=fusion, crop_size=args.crop_size,
                                     n_action_steps=args.n_action_steps)
    except ValueError as e:
        raise SystemExit(str(e)) from None
    pretrained = None if args.no_pretrain else Path(args.pretrained or default_encoder_path(args.size))
    if pretrained is not None and not pretrained.is_file():
        raise SystemExit(f"no pretrained image encoder at {pretrained}: run `insertbench pretrain rgbd-encoder "
                         f"--size {args.size}` first, pass --pretrained FILE, or train from scratch with --no-pretrain")
    demos, env_id = load_dataset_demos(args.dataset)
    env = gym.make(env_id, disable_env_checker=True)
    K_full = env.unwrapped.camera_intrinsics()  # the 640 x 480 image the crops are parts of
    env.close()
    tc, out, state = training_run(args, lambda: sum(len(d.labels) for d in demos))
    try:
        result, goal = train(demos, config, tc, K_full, pretrained, progress=not args.quiet,
                             desc=f"train {args.policy} ({args.size})", state_path=state)
    except ValueError as e:
        raise SystemExit(str(e)) from e
    training = training_record(args, tc, result, env_id, len(demos), torch.get_num_threads(),
                               crop_size=config.crop_size, pretrained=None if pretrained is None else str(pretrained),
                               goal="the seated last frame of demonstration 0")
    save_checkpoint(out, result.model, result.normalizer, K_full, goal, training)
    state.unlink(missing_ok=True)
    report_training(args, training, out)
    return 0
