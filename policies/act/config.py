"""Configuration of ACT: ``ACTConfig`` rebuilds the network and runs it (stored in the
checkpoint), ``ACTTrainConfig`` is how it was trained (stored beside it, for the record).

Two sizes (docs/policies.md). ``paper`` is ACT's: a ResNet-18 backbone (widths 64-512), a
transformer of width 512 (8 heads, feed-forward 3200) with 4 encoder and 7 decoder layers,
the CVAE encoder as deep as the encoder, latent 32, KL weight 10, dropout 0.1, chunk k = 60
(ACT's k = 100 at 50 Hz is 2 s; 60 steps at 30 Hz is the same 2 s). ``cpu`` keeps every
part and the chunk, narrower and shallower, to fit an evaluation on two cores.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

# size -> (backbone widths, hidden, heads, feed-forward, encoder layers, decoder layers)
SIZES = {
    "paper": ((64, 128, 256, 512), 512, 8, 3200, 4, 7),
    "cpu": ((16, 32, 64, 128), 128, 4, 512, 2, 2),
}
CAMERAS = ("front", "wrist")  # the images it reads: <camera>_rgb (obs_mode "images")
PROPRIO_KEY = "ee_pose"  # the reported end-effector pose, translation + R6D
POSE_DIM = 9


@dataclass(frozen=True)
class ACTConfig:
    backbone_widths: tuple[int, ...] = SIZES["cpu"][0]  # ResNet-18's four stages (2 basic blocks each)
    hidden_dim: int = SIZES["cpu"][1]
    n_heads: int = SIZES["cpu"][2]
    ff_dim: int = SIZES["cpu"][3]
    enc_layers: int = SIZES["cpu"][4]
    dec_layers: int = SIZES["cpu"][5]
    vae_enc_layers: int = SIZES["cpu"][4]  # ACT: as deep as the encoder
    latent_dim: int = 32
    dropout: float = 0.1
    chunk_size: int = 60  # k: 2 s at 30 Hz
    image_hw: tuple[int, int] = (96, 128)  # (height, width) of the frames it was built for
    cameras: tuple[str, ...] = CAMERAS
    # Temporal ensembling (ACT): every step predicts a chunk; the action at t averages every
    # chunk's prediction for t with weights exp(-m i), i = 0 for the oldest.
    temporal_ensemble: bool = True
    ensemble_m: float = 0.01
    n_action_steps: int = 1  # without ensembling: steps of each chunk executed before the next query

    def __post_init__(self):
        if len(self.backbone_widths) != 4:
            raise ValueError(f"backbone_widths must be ResNet-18's four stage widths, got {self.backbone_widths}")
        if self.hidden_dim % self.n_heads:
            raise ValueError(f"hidden_dim {self.hidden_dim} must be divisible by n_heads {self.n_heads}")
        if min(self.image_hw) < 32:
            raise ValueError(f"image_hw must be at least 32 x 32 (five halvings), got {self.image_hw}")
        if not 1 <= self.n_action_steps <= self.chunk_size:
            raise ValueError(f"n_action_steps must be in [1, chunk_size={self.chunk_size}], got {self.n_action_steps}")
        if self.chunk_size < 1 or self.latent_dim < 1 or self.ensemble_m < 0:
            raise ValueError("chunk_size and latent_dim must be >= 1 and ensemble_m >= 0")
        if not self.cameras or set(self.cameras) - set(CAMERAS):
            raise ValueError(f"cameras must be some of {CAMERAS}, got {self.cameras}")

    @property
    def observations(self) -> tuple[str, ...]:
        return tuple(f"{c}_rgb" for c in self.cameras) + (PROPRIO_KEY,)

    @classmethod
    def for_size(cls, size: str, **overrides) -> "ACTConfig":
        if size not in SIZES:
            raise ValueError(f"unknown size {size!r}; expected one of {tuple(SIZES)}")
        widths, hidden, heads, ff, enc, dec = SIZES[size]
        return cls(**{"backbone_widths": widths, "hidden_dim": hidden, "n_heads": heads, "ff_dim": ff,
                      "enc_layers": enc, "dec_layers": dec, "vae_enc_layers": enc, **overrides})

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "ACTConfig":
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise ValueError(f"unknown ACTConfig fields {sorted(unknown)}")
        tuples = {k: tuple(d[k]) for k in ("backbone_widths", "image_hw", "cameras") if k in d}
        return cls(**{**d, **tuples})


@dataclass(frozen=True)
class ACTTrainConfig:
    steps: int = 14000  # ACT: 2000 epochs of one random step per episode, 50 episodes, batch 8
    batch_size: int = 8  # ACT's
    lr: float = 1e-5  # ACT's (backbone and transformer alike)
    weight_decay: float = 1e-4  # ACT's
    kl_weight: float = 10.0  # ACT's beta
    seed: int = 0

    def __post_init__(self):
        if self.steps < 1 or self.batch_size < 1:
            raise ValueError(f"steps and batch_size must be >= 1, got {self.steps}, {self.batch_size}")
        if self.lr <= 0 or self.kl_weight < 0:
            raise ValueError(f"lr must be positive and kl_weight >= 0, got {self.lr}, {self.kl_weight}")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)
