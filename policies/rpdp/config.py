"""Configuration of RPDP (the gated RGBD-augmented pose diffusion policy, Sun et al., Sec. III-B)
and of its "w/ Cat" ablation.

``RPDPConfig`` holds PoseDP's own config (``pose``: pose encoder, U-Net, diffusion, all of it
PoseDP's) and what RPDP adds: the goal-conditioned RGBD image encoder, the fusion and the crop
size the policy asks the env for. Two sizes (docs/policies.md, "RPDP"):

- ``paper``: RefineNet's widths (stem 64 -> 128, joined 256, tokens 512), 320 px crops
  as the paper, 2 x 2 patches: 20 x 20 = 400 tokens x 3 = **1200-d f_img** (the paper's);
- ``cpu``: stem 16 -> 32, joined 64, tokens 64, 96 px crops (the env's default), 1 x 1
  patches: 12 x 12 = 144 tokens x 3 = 432-d f_img; the default.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from insertbench.policies.posedp.config import PoseDPConfig, check_fields

FUSIONS = ("prgf", "cat")  # RPDP (pose-guided residual gated fusion), RPDP w/ Cat
GOALS = ("demo", "env")  # the goal crop: a demonstration's seated last frame; the env's true render (privileged)
DOWNSAMPLE = 8  # the image encoder's stride before patching (three stride-2 convolutions)

IMAGE_SIZES = {
    "cpu": {"crop_size": 96, "stem_dims": (16, 32), "embed_dim": 64, "patch_size": 1},
    "paper": {"crop_size": 320, "stem_dims": (64, 128), "embed_dim": 512, "patch_size": 2},
}


@dataclass(frozen=True)
class RPDPConfig:
    pose: PoseDPConfig = field(default_factory=PoseDPConfig)
    fusion: str = "prgf"
    crop_size: int = 96
    stem_dims: tuple[int, int] = (16, 32)  # the shared stem's two convolutions (RefineNet: 64, 128)
    embed_dim: int = 64  # the token width (RefineNet: 512)
    patch_size: int = 1
    token_dim: int = 3  # each token's output (the seed code's Linear(512, 3)); f_img = tokens x token_dim
    n_heads: int = 4
    image_feature_dim: int = 128  # f_img' (the paper's 128, = the pose feature)
    xyz_scale_m: float = 0.05  # the XYZ map is (point - target position) / this, clipped to +-XYZ_CLIP

    def __post_init__(self):
        if self.fusion not in FUSIONS:
            raise ValueError(f"unknown fusion {self.fusion!r}; expected one of {FUSIONS}")
        if self.pose.encoder != "disentangled":
            raise ValueError("RPDP builds on PoseDP's disentangled pose encoder")
        if self.crop_size % (DOWNSAMPLE * self.patch_size):
            raise ValueError(f"crop_size {self.crop_size} must be a multiple of {DOWNSAMPLE * self.patch_size} "
                             f"(stride {DOWNSAMPLE} x patch {self.patch_size})")
        if self.embed_dim % self.n_heads:
            raise ValueError(f"embed_dim {self.embed_dim} must be divisible by n_heads {self.n_heads}")
        if self.image_feature_dim != self.pose.feature_dim and self.fusion == "prgf":
            raise ValueError("PRGF adds f_img' to f_pose: image_feature_dim must equal the pose feature_dim")
        if self.xyz_scale_m <= 0:
            raise ValueError(f"xyz_scale_m must be positive, got {self.xyz_scale_m}")

    @property
    def n_tokens(self) -> int:
        return (self.crop_size // (DOWNSAMPLE * self.patch_size)) ** 2

    @property
    def image_dim(self) -> int:
        """Size of f_img."""
        return self.n_tokens * self.token_dim

    @classmethod
    def for_size(cls, size: str, fusion: str = "prgf", crop_size: int | None = None, **pose_overrides) -> "RPDPConfig":
        if size not in IMAGE_SIZES:
            raise ValueError(f"unknown size {size!r}; expected one of {tuple(IMAGE_SIZES)}")
        image = dict(IMAGE_SIZES[size])
        if crop_size is not None:
            image["crop_size"] = crop_size
        return cls(pose=PoseDPConfig.for_size(size, **pose_overrides), fusion=fusion, **image)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "RPDPConfig":
        check_fields(cls, d)
        d = dict(d)
        d["pose"] = PoseDPConfig.from_dict(d.get("pose", {}))
        if "stem_dims" in d:
            d["stem_dims"] = tuple(d["stem_dims"])
        return cls(**d)
