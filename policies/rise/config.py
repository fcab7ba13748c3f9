"""Configuration of the RISE-like baseline (docs/policies.md, "RISE-like baseline").

``RiseConfig`` is everything needed to rebuild the network and sample from it; it is
stored in the checkpoint. It carries the fields PoseDP's diffusion head reads
(``PoseDiffusionModel``: U-Net, DDIM, horizon) under the same names. Two sizes:

- ``cpu``: set abstraction 1024 -> 256 -> 64 point tokens (16 neighbours), a 2-layer
  transformer encoder of width 128, U-Net down_dims (64, 128); the default;
- ``paper``: 1024 -> 512 -> 128 tokens (32 neighbours), RISE's transformer (width 512,
  8 heads, 4 encoder layers, 1 decoder layer, feed-forward 2048) and the U-Net of
  Diffusion Policy / PoseDP ``paper`` (256, 512).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from insertbench.policies.posedp.config import SIZES as UNET_SIZES
from insertbench.policies.posedp.config import check_diffusion_head

# size -> the encoder's and the transformer's settings (the U-Net's are PoseDP's, UNET_SIZES).
SIZES = {
    "cpu": {"n_centroids": (256, 64), "n_neighbours": 16, "sa_widths": (64, 128), "feature_dim": 128,
            "n_heads": 4, "n_encoder_layers": 2, "feedforward_dim": 512},
    "paper": {"n_centroids": (512, 128), "n_neighbours": 32, "sa_widths": (128, 256), "feature_dim": 512,
              "n_heads": 8, "n_encoder_layers": 4, "feedforward_dim": 2048},
}


@dataclass(frozen=True)
class RiseConfig:
    n_points: int = 1024  # the env's pointcloud (InsertionEnv n_points)
    # PointNet++-style set abstraction: farthest-point centroids per level, k nearest neighbours.
    n_centroids: tuple[int, ...] = SIZES["cpu"]["n_centroids"]
    n_neighbours: int = SIZES["cpu"]["n_neighbours"]
    sa_widths: tuple[int, ...] = SIZES["cpu"]["sa_widths"]  # output channels of each level
    # Transformer over the last level's tokens; one learned readout query (RISE's action token).
    feature_dim: int = SIZES["cpu"]["feature_dim"]  # token width = the U-Net's condition
    n_heads: int = SIZES["cpu"]["n_heads"]
    n_encoder_layers: int = SIZES["cpu"]["n_encoder_layers"]
    n_decoder_layers: int = 1
    feedforward_dim: int = SIZES["cpu"]["feedforward_dim"]
    dropout: float = 0.0
    # The diffusion head: PoseDP's U-Net and DDIM (insertbench.policies.posedp).
    down_dims: tuple[int, ...] = UNET_SIZES["cpu"]
    diffusion_step_embed_dim: int = 256
    kernel_size: int = 5
    n_groups: int = 8
    horizon: int = 20  # RISE's action chunk: h absolute end-effector poses
    pose_dim: int = 9  # translation (m, base frame) + R6D: the env action
    num_train_timesteps: int = 100
    beta_schedule: str = "squaredcos_cap_v2"
    num_inference_steps: int = 10
    n_action_steps: int = 8  # executed per chunk (receding horizon), as PoseDP

    def __post_init__(self):
        if not (len(self.n_centroids) == len(self.sa_widths) >= 1):
            raise ValueError(f"n_centroids {self.n_centroids} and sa_widths {self.sa_widths} need one entry "
                             "per set-abstraction level")
        sizes = (self.n_points, *self.n_centroids)
        if any(b > a for a, b in zip(sizes, sizes[1:])) or min(sizes) < 1:
            raise ValueError(f"each level must keep at most the points of the one before: {sizes}")
        if not 1 <= self.n_neighbours <= self.n_points:
            raise ValueError(f"n_neighbours must be in [1, n_points={self.n_points}], got {self.n_neighbours}")
        if self.feature_dim % self.n_heads:
            raise ValueError(f"feature_dim {self.feature_dim} must be divisible by n_heads {self.n_heads}")
        check_diffusion_head(self)

    @classmethod
    def for_size(cls, size: str, **overrides) -> "RiseConfig":
        if size not in SIZES:
            raise ValueError(f"unknown size {size!r}; expected one of {tuple(SIZES)}")
        return cls(**{**SIZES[size], "down_dims": UNET_SIZES[size], **overrides})

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "RiseConfig":
        known = {f.name: f for f in dataclasses.fields(cls)}
        unknown = set(d) - set(known)
        if unknown:
            raise ValueError(f"unknown RiseConfig fields {sorted(unknown)}")
        tuples = {k: tuple(v) for k, v in d.items() if isinstance(v, list)}  # JSON lists back to tuples
        return cls(**{**d, **tuples})
