"""RPDP's training samples from ``pose+rgbd`` demonstrations: PoseDP's pairs (observed
T_t^s at t, the next h) plus, per step, the current crop and its demonstration's goal crop
(the seated last frame), kept as uint8 colour and float depth and turned into encoder
input batch by batch (``encoder_input``), so that ten demonstrations fit in memory.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from insertbench.policies.posedp.data import training_pairs
from insertbench.policies.rpdp.rgbd import Frame, encoder_input, frame_of, stack_frames

IMAGE_KEYS = ("rgb", "depth", "crop_box", "target_pose", "T_base_camera")


def demo_frame(demo, t: int, K_full: np.ndarray) -> Frame:
    """Step ``t`` of a demonstration as a Frame (``t = -1``: its seated last frame)."""
    obs = demo.observations
    missing = [k for k in IMAGE_KEYS if k not in obs]
    if missing:
        raise ValueError(f"the demonstration has no {', '.join(missing)}: record it with `insertbench demos "
                         f"--obs pose+rgbd` (RPDP needs the crops)")
    return frame_of({k: obs[k][t] for k in IMAGE_KEYS}, K_full)


@dataclass
class ImageSamples:
    """The crops of every training pair (current: one per pair; goal: one per demo)."""

    current: tuple[torch.Tensor, ...]  # stack_frames of N frames
    goal: tuple[torch.Tensor, ...]  # stack_frames of n_demos frames
    goal_index: torch.Tensor  # (N,) which demo's goal each pair has

    def batch(self, idx: torch.Tensor, xyz_scale_m: float) -> tuple[torch.Tensor, torch.Tensor]:
        """(current, goal) encoder input (B, 6, S, S) of pairs ``idx``."""
        g = self.goal_index[idx]
        return (encoder_input(*(t[idx] for t in self.current), xyz_scale_m),
                encoder_input(*(t[g] for t in self.goal), xyz_scale_m))


def training_samples(demos: Sequence, horizon: int, K_full: np.ndarray, crop_size: int
                     ) -> tuple[np.ndarray, np.ndarray, ImageSamples]:
    """-> PoseDP's (obs (N, 9), chunks (N, h, 9)) and the crops of the same N steps."""
    obs, chunks = training_pairs(demos, horizon)
    current, goal, goal_index = [], [], []
    for i, demo in enumerate(demos):
        T = np.asarray(demo.labels).shape[0]
        goal.append(demo_frame(demo, -1, K_full))
        current += [demo_frame(demo, t, K_full) for t in range(T)]
        goal_index += [i] * T
    if current[0].rgb.shape[0] != crop_size:
        raise ValueError(f"the demonstrations' crops are {current[0].rgb.shape[0]} px, the policy's {crop_size} px: "
                         f"record them with `insertbench demos --obs pose+rgbd --crop-size {crop_size}`")
    return obs, chunks, ImageSamples(stack_frames(current), stack_frames(goal), torch.as_tensor(goal_index))
