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
