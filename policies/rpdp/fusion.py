"""Fusion of the pose feature f_pose (B, 128) and the image feature f_img (Sun et al., Fig. 4b).

- ``GatedFusion`` (PRGF, RPDP): f_img' = ReLU(LayerNorm(Linear(f_img))) (128);
  W_g = sigmoid(Linear(f_pose)); f_fusion = f_pose + W_g * f_img'. The last gate computed is
  kept (``last_gate``, (B, 128)) for the policy to report.
- ``ConcatFusion`` (RPDP w/ Cat): f_fusion = Linear(concat(f_pose, f_img')), projected to the
  U-Net's conditioning size (the pose feature size).
"""

from __future__ import annotations

import torch
from torch import nn


def compress(image_dim: int, feature_dim: int) -> nn.Sequential:
    """The paper's MLP layer: Linear, LayerNorm, ReLU."""
    return nn.Sequential(nn.Linear(image_dim, feature_dim), nn.LayerNorm(feature_dim), nn.ReLU())


class GatedFusion(nn.Module):
    def __init__(self, pose_dim: int, image_dim: int):
        super().__init__()
        self.compress = compress(image_dim, pose_dim)
        self.gate = nn.Sequential(nn.Linear(pose_dim, pose_dim), nn.Sigmoid())
        self.last_gate: torch.Tensor | None = None

    def forward(self, f_pose: torch.Tensor, f_img: torch.Tensor) -> torch.Tensor:
        gate = self.gate(f_pose)
        self.last_gate = gate.detach()
        return f_pose + gate * self.compress(f_img)


class ConcatFusion(nn.Module):
    def __init__(self, pose_dim: int, image_dim: int, feature_dim: int):
        super().__init__()
        self.compress = compress(image_dim, feature_dim)
        self.projection = nn.Linear(pose_dim + feature_dim, pose_dim)
        self.last_gate = None  # no gate

    def forward(self, f_pose: torch.Tensor, f_img: torch.Tensor) -> torch.Tensor:
        return self.projection(torch.cat([f_pose, self.compress(f_img)], dim=-1))
