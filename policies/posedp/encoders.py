"""Pose encoders: one observed relative pose T_t^s (normalised translation + R6D, 9 values)
-> a ``feature_dim`` feature that conditions the U-Net.

- ``DisentangledPoseEncoder`` (PoseDP, the paper's Sec. III-A): a translation network on t
  and a rotation network on the 3x3 rotation R, each a 3-layer MLP with LayerNorm and
  GELU to ``branch_dim`` (64); the two features are two tokens of one Transformer encoder
  layer (self-attention between translation and rotation); the tokens, concatenated
  (2 x 64 = 128), are projected linearly to the pose feature.
- ``MLPPoseEncoder`` (SPOT-style, the paper's "PoseDP w/ MLP"): the same kind of MLP on
  the whole 9-vector, straight to the pose feature.
"""

from __future__ import annotations

import torch
from torch import nn


def mlp(in_dim: int, hidden_dim: int, out_dim: int) -> nn.Sequential:
    """Three linear layers, LayerNorm + GELU after the first two."""
    return nn.Sequential(nn.Linear(in_dim, hidden_dim), nn.LayerNorm(hidden_dim), nn.GELU(),
                         nn.Linear(hidden_dim, hidden_dim), nn.LayerNorm(hidden_dim), nn.GELU(),
                         nn.Linear(hidden_dim, out_dim))


def r6d_to_matrix(r6d: torch.Tensor) -> torch.Tensor:
    """(..., 6) R6D -> (..., 3, 3) rotation, Gram-Schmidt from column 1 (as insertbench.se3)."""
    a1, a2 = r6d[..., :3], r6d[..., 3:]
    b1 = nn.functional.normalize(a1, dim=-1)
    b2 = nn.functional.normalize(a2 - (b1 * a2).sum(-1, keepdim=True) * b1, dim=-1)
    return torch.stack([b1, b2, torch.linalg.cross(b1, b2, dim=-1)], dim=-1)


class DisentangledPoseEncoder(nn.Module):
    def __init__(self, feature_dim: int = 128, branch_dim: int = 64, hidden_dim: int = 128,
                 n_heads: int = 4, dropout: float = 0.0):
        super().__init__()
        self.translation_net = mlp(3, hidden_dim, branch_dim)
        self.rotation_net = mlp(9, hidden_dim, branch_dim)
        # Which token is which: attention alone is blind to the order of the two tokens.
        self.token_embedding = nn.Parameter(torch.zeros(2, branch_dim))
        self.transformer = nn.TransformerEncoderLayer(
            d_model=branch_dim, nhead=n_heads, dim_feedforward=4 * branch_dim, dropout=dropout,
            activation="gelu", batch_first=True, norm_first=True)
        self.projection = nn.Linear(2 * branch_dim, feature_dim)

    def forward(self, pose9: torch.Tensor) -> torch.Tensor:
        """(B, 9) normalised translation + R6D -> (B, feature_dim)."""
        F_t = self.translation_net(pose9[:, :3])
        F_r = self.rotation_net(r6d_to_matrix(pose9[:, 3:]).flatten(-2))
        tokens = torch.stack([F_t, F_r], dim=1) + self.token_embedding
        return self.projection(self.transformer(tokens).flatten(1))


class MLPPoseEncoder(nn.Module):
    def __init__(self, feature_dim: int = 128, hidden_dim: int = 128):
        super().__init__()
        self.net = mlp(9, hidden_dim, feature_dim)

    def forward(self, pose9: torch.Tensor) -> torch.Tensor:
        return self.net(pose9)
