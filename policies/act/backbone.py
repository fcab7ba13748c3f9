"""A ResNet-18-shaped image backbone, written here (no torchvision).

He et al.'s ResNet-18: a 7 x 7 stride-2 stem and a 3 x 3 stride-2 max pool, then four stages
of two basic blocks (3 x 3 convolutions, identity or 1 x 1 projection shortcuts), the last
three halving the resolution: output stride 32. ACT starts from torchvision's ImageNet
weights with frozen batch norm; nothing can be downloaded here, so it is trained from
scratch, and with GroupNorm in place of batch norm (Diffusion Policy's choice for vision
encoders trained from scratch: batch statistics of ACT's batch of 8 are noisy, and an
evaluation must not depend on which episodes share a batch).
"""

from __future__ import annotations

import torch
from torch import nn


def _norm(channels: int) -> nn.GroupNorm:
    return nn.GroupNorm(min(32, max(1, channels // 4)), channels)


class BasicBlock(nn.Module):
    def __init__(self, c_in: int, c_out: int, stride: int):
        super().__init__()
        self.conv1 = nn.Conv2d(c_in, c_out, 3, stride, 1, bias=False)
        self.norm1 = _norm(c_out)
        self.conv2 = nn.Conv2d(c_out, c_out, 3, 1, 1, bias=False)
        self.norm2 = _norm(c_out)
        self.shortcut = (nn.Identity() if stride == 1 and c_in == c_out else
                         nn.Sequential(nn.Conv2d(c_in, c_out, 1, stride, bias=False), _norm(c_out)))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = torch.relu(self.norm1(self.conv1(x)))
        return torch.relu(self.norm2(self.conv2(y)) + self.shortcut(x))


class ResNet18(nn.Module):
    """(B, 3, H, W) -> (B, widths[-1], ceil(H / 32), ceil(W / 32)) feature map."""

    def __init__(self, widths: tuple[int, int, int, int] = (64, 128, 256, 512)):
        super().__init__()
        self.stem = nn.Sequential(nn.Conv2d(3, widths[0], 7, 2, 3, bias=False), _norm(widths[0]), nn.ReLU(),
                                  nn.MaxPool2d(3, 2, 1))
        stages, c_in = [], widths[0]
        for i, c_out in enumerate(widths):
            stride = 1 if i == 0 else 2
            stages.append(nn.Sequential(BasicBlock(c_in, c_out, stride), BasicBlock(c_out, c_out, 1)))
            c_in = c_out
        self.stages = nn.Sequential(*stages)
        self.out_channels = widths[-1]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.stages(self.stem(x))
