"""What the imitation commands of ``insertbench train`` share: reading a demo dataset and the
default checkpoint path (insertbench.policies.cli, insertbench.policies.act.cli)."""

from __future__ import annotations

import re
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
    """Torch on ``threads`` threads (SystemExit below 1); -> the torch module."""
    import torch

    if threads < 1:
        raise SystemExit(f"--threads must be >= 1, got {threads}")
    torch.set_num_threads(threads)
    return torch
