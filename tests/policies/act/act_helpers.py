"""Tiny ACT configs and synthetic demonstrations for the ACT tests (importable by name:
the folder is on sys.path, as for tests/entry_point_helpers.py)."""

from types import SimpleNamespace

import numpy as np

from insertbench.policies.act.config import ACTConfig


def tiny_config(**overrides) -> ACTConfig:
    """A few thousand parameters: every part of ACT, small enough for a unit test."""
    return ACTConfig(**{"backbone_widths": (4, 8, 8, 8), "hidden_dim": 16, "n_heads": 2, "ff_dim": 32,
                        "enc_layers": 1, "dec_layers": 1, "vae_enc_layers": 1, "chunk_size": 10, **overrides})


def synthetic_demo(n_steps: int = 30, seed: int = 0, hw=(96, 128)) -> SimpleNamespace:
    rng = np.random.default_rng(seed)
    ee = np.tile([0.3, 0.0, 0.1, 1, 0, 0, 0, -1, 0], (n_steps + 1, 1)).astype(float)
    ee[:, :3] += np.cumsum(rng.normal(0, 1e-3, (n_steps + 1, 3)), axis=0)
    frames = {f"{c}_rgb": rng.integers(0, 256, (n_steps + 1, *hw, 3), dtype=np.uint8) for c in ("front", "wrist")}
    return SimpleNamespace(observations={"ee_pose": ee, **frames}, actions=ee[1:].copy(), n_steps=n_steps)
