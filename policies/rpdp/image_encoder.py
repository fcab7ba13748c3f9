"""The goal-conditioned RGBD image encoder (Sun et al., Fig. 4a), RefineNet's shape
(FoundationPose, Wen et al. 2024; as the seed code sunhan1997/PoseInsert uses it):

    I_c, I_g (6 x S x S each: RGB + XYZ, policies/rpdp/rgbd.py)
      -> one shared stem (the same weights on both): conv 7x7 /2, conv 3x3 /2, residual block
      -> concatenated channel-wise -> residual block, conv 3x3 /2, residual block   (S / 8)
      -> patch tokens (a patch_size x patch_size convolution) + learned position embedding
      -> one Transformer encoder layer -> Linear(embed_dim, token_dim) per token
      -> flattened: f_img (n_tokens x token_dim; 1200 at the ``paper`` size, 432 at ``cpu``)

RefineNet has two residual blocks per stage and 512-wide tokens; the ``cpu`` size keeps its
layout with one block per stage and narrower layers (policies/rpdp/config.py). BatchNorm as
RefineNet (its ``use_BN``).
"""

from __future__ import annotations

import torch
from torch import nn

from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.rgbd import CHANNELS


def conv_bn_relu(c_in: int, c_out: int, kernel_size: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(nn.Conv2d(c_in, c_out, kernel_size, stride, kernel_size // 2, bias=False),
                         nn.BatchNorm2d(c_out), nn.ReLU(inplace=True))


class ResidualBlock(nn.Module):
    """ResNet's basic block (He et al.): two 3x3 convolutions and the identity."""

    def __init__(self, channels: int):
        super().__init__()
        self.body = nn.Sequential(conv_bn_relu(channels, channels, 3),
                                  nn.Conv2d(channels, channels, 3, 1, 1, bias=False), nn.BatchNorm2d(channels))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.relu(x + self.body(x))


class GoalConditionedRGBDEncoder(nn.Module):
    def __init__(self, config: RPDPConfig):
        super().__init__()
        c1, c2 = config.stem_dims
        self.stem = nn.Sequential(conv_bn_relu(CHANNELS, c1, 7, 2), conv_bn_relu(c1, c2, 3, 2), ResidualBlock(c2))
        self.joint = nn.Sequential(ResidualBlock(2 * c2), conv_bn_relu(2 * c2, config.embed_dim, 3, 2),
                                   ResidualBlock(config.embed_dim))
        self.patch = nn.Conv2d(config.embed_dim, config.embed_dim, config.patch_size, config.patch_size)
        self.position = nn.Parameter(torch.zeros(1, config.n_tokens, config.embed_dim))
        nn.init.trunc_normal_(self.position, std=0.02)
        self.transformer = nn.TransformerEncoderLayer(config.embed_dim, config.n_heads, config.embed_dim,
                                                      dropout=0.0, batch_first=True)
        self.head = nn.Linear(config.embed_dim, config.token_dim)
        self.n_tokens = config.n_tokens

    def forward(self, current: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        """(B, 6, S, S) current and goal crops -> f_img (B, n_tokens x token_dim)."""
        if current.shape != goal.shape:
            raise ValueError(f"current {tuple(current.shape)} and goal {tuple(goal.shape)} crops differ in shape")
        B = current.shape[0]
        features = self.stem(torch.cat([current, goal]))  # one pass of the shared stem over both
        joint = self.joint(torch.cat([features[:B], features[B:]], dim=1))
        tokens = self.patch(joint).flatten(2).transpose(1, 2)
        if tokens.shape[1] != self.n_tokens:
            raise ValueError(f"{tokens.shape[1]} tokens from a {current.shape[-1]} px crop; the encoder was "
                             f"built for {self.n_tokens} (its crop_size)")
        return self.head(self.transformer(tokens + self.position)).flatten(1)

