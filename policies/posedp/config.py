"""Configuration of the pose diffusion policies (PoseDP and the SPOT-style baseline).

``PoseDPConfig`` is everything needed to rebuild the network and sample from it; it is
stored in the checkpoint. ``TrainConfig`` is how it was trained (stored beside it, for the
record). Two sizes (docs/policies.md):

- ``paper``: U-Net down_dims (256, 512): 17.2 M parameters in the U-Net, 17.3 M in all;
- ``cpu``: U-Net down_dims (64, 128): 2.0 M in the U-Net, 2.1 M in all; the default.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

ENCODERS = ("disentangled", "mlp")
SIZES = {"paper": (256, 512), "cpu": (64, 128)}


def check_fields(cls, d: dict) -> None:
    """A stored config must name only fields of ``cls`` (a checkpoint of another version)."""
    unknown = set(d) - {f.name for f in dataclasses.fields(cls)}
    if unknown:
        raise ValueError(f"unknown {cls.__name__} fields {sorted(unknown)}")


def check_diffusion_head(config) -> None:
    """ValueError unless the diffusion head's settings of ``config`` (PoseDP's, or another
    config with the same fields: insertbench.policies.rise) fit together."""
    if not 1 <= config.n_action_steps <= config.horizon:
        raise ValueError(f"n_action_steps must be in [1, horizon={config.horizon}], got {config.n_action_steps}")
    if not 1 <= config.num_inference_steps <= config.num_train_timesteps:
        raise ValueError(f"num_inference_steps must be in [1, {config.num_train_timesteps}], "
                         f"got {config.num_inference_steps}")
    if config.horizon % (2 ** (len(config.down_dims) - 1)):
        raise ValueError(f"horizon {config.horizon} must be divisible by 2^(levels - 1) "
                         f"for down_dims {config.down_dims}")


@dataclass(frozen=True)
class PoseDPConfig:
    encoder: str = "disentangled"  # PoseDP; "mlp" is the SPOT-style baseline
    down_dims: tuple[int, ...] = SIZES["cpu"]
    diffusion_step_embed_dim: int = 256
    kernel_size: int = 5
    n_groups: int = 8
    feature_dim: int = 128  # the pose feature F_pose
    branch_dim: int = 64  # F_t and F_r of the disentangled encoder
    encoder_hidden_dim: int = 128
    n_heads: int = 4
    encoder_dropout: float = 0.0
    horizon: int = 20  # h predicted future relative poses
    pose_dim: int = 9  # translation (m) + R6D
    # diffusers DDIMScheduler, as the paper: sample prediction, clipped to [-1, 1].
    num_train_timesteps: int = 100
    beta_schedule: str = "squaredcos_cap_v2"
    num_inference_steps: int = 10
    # Receding horizon: execute this many of the h steps, then predict again (at 30 Hz,
    # 8 steps = 0.27 s, Diffusion Policy's default).
    n_action_steps: int = 8

    def __post_init__(self):
        if self.encoder not in ENCODERS:
            raise ValueError(f"unknown encoder {self.encoder!r}; expected one of {ENCODERS}")
        check_diffusion_head(self)

    @classmethod
    def for_size(cls, size: str, **overrides) -> "PoseDPConfig":
        if size not in SIZES:
            raise ValueError(f"unknown size {size!r}; expected one of {tuple(SIZES)}")
        return cls(down_dims=SIZES[size], **overrides)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "PoseDPConfig":
        check_fields(cls, d)
        return cls(**{**d, "down_dims": tuple(d.get("down_dims", SIZES["cpu"]))})


@dataclass(frozen=True)
class TrainConfig:
    steps: int = 3000
    batch_size: int = 80  # the paper's
    lr: float = 3e-4  # the paper's (AdamW)
    weight_decay: float = 1e-6
    warmup_steps: int | None = None  # linear warm-up, then cosine decay; None: min(500, steps // 10)
    ema_decay: float = 0.9999  # upper bound; the warm-up schedule 1 - (1 + step)^-ema_power sets it early
    ema_power: float = 0.75
    seed: int = 0

    def __post_init__(self):
        if self.steps < 1 or self.batch_size < 1:
            raise ValueError(f"steps and batch_size must be >= 1, got {self.steps}, {self.batch_size}")
        if self.lr <= 0:
            raise ValueError(f"lr must be positive, got {self.lr}")

    @property
    def effective_warmup_steps(self) -> int:
        return min(500, self.steps // 10) if self.warmup_steps is None else self.warmup_steps

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)
