"""The image encoder's input: an RGBD crop as RGB plus an XYZ map, as FoundationPose's
RefineNet takes it (the seed code, sunhan1997/PoseInsert, feeds RefineNet RGB and the
XYZ map back-projected from depth with the camera intrinsics, 6 channels).

The XYZ map is every pixel's point in the camera frame (OpenCV), minus the *estimated*
target position, divided by ``xyz_scale_m`` and clipped to +-``XYZ_CLIP`` (RefineNet
centres its map on the pose hypothesis and scales it by the object's size); pixels
without depth (0, dropped at depth edges) are 0. RGB is scaled to [0, 1].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from insertbench import se3
from insertbench.perception.crop import crop_intrinsics

XYZ_CLIP = 2.0
CHANNELS = 6  # RGB + XYZ


@dataclass(frozen=True)
class Frame:
    """One crop and what back-projects it: (S, S, 3) uint8, (S, S) metres, the crop's
    pinhole matrix (3, 3) and the estimated target position in the camera frame (3,)."""

    rgb: np.ndarray
    depth: np.ndarray
    K_crop: np.ndarray
    target_c: np.ndarray


def target_in_camera(obs: dict) -> np.ndarray:
    """The estimated target position in the camera frame, from ``target_pose`` (base frame)
    and ``T_base_camera``."""
    T_b_c = np.asarray(obs["T_base_camera"], dtype=float).reshape(4, 4)
    T_b_t = se3.pose9_to_pose(np.asarray(obs["target_pose"], dtype=float))
    return (se3.inverse(T_b_c) @ T_b_t)[:3, 3]


def frame_of(obs: dict, K_full: np.ndarray, prefix: str = "") -> Frame:
    """The current crop of an observation (``prefix=""``) or its goal crop (``"goal_"``:
    the env's rendered goal, with ``goal_crop_box``), back-projected about the current
    target estimate (the target does not move in an episode)."""
    rgb, depth = np.asarray(obs[f"{prefix}rgb"]), np.asarray(obs[f"{prefix}depth"], dtype=np.float32)
    if rgb.ndim != 3 or rgb.shape[:2] != depth.shape or rgb.shape[0] != rgb.shape[1]:
        raise ValueError(f"expected a square (S, S, 3) crop and (S, S) depth, got {rgb.shape}, {depth.shape}")
    K = crop_intrinsics(np.asarray(K_full, dtype=float), np.asarray(obs[f"{prefix}crop_box"], dtype=float),
                        rgb.shape[0])
    return Frame(rgb, depth, K, target_in_camera(obs))


def stack_frames(frames: list[Frame]) -> tuple[torch.Tensor, ...]:
    """Frames -> batched tensors (rgb uint8 (B, S, S, 3), depth, K_crop, target_c) for ``encoder_input``."""
    return (torch.as_tensor(np.stack([f.rgb for f in frames])),
            torch.as_tensor(np.stack([f.depth for f in frames]), dtype=torch.float32),
            torch.as_tensor(np.stack([f.K_crop for f in frames]), dtype=torch.float32),
            torch.as_tensor(np.stack([f.target_c for f in frames]), dtype=torch.float32))


def encoder_input(rgb: torch.Tensor, depth: torch.Tensor, K_crop: torch.Tensor, target_c: torch.Tensor,
                  xyz_scale_m: float) -> torch.Tensor:
    """(B, S, S, 3) uint8, (B, S, S) m, (B, 3, 3), (B, 3) -> (B, 6, S, S) float32: RGB in [0, 1]
    and the normalised XYZ map."""
    S = depth.shape[-1]
    centre = torch.arange(S, dtype=torch.float32) + 0.5  # pixel centres, as insertbench.perception.crop.point_cloud
    fx, fy = K_crop[:, 0, 0, None, None], K_crop[:, 1, 1, None, None]
    cx, cy = K_crop[:, 0, 2, None, None], K_crop[:, 1, 2, None, None]
    x = (centre[None, None, :] - cx) / fx * depth
    y = (centre[None, :, None] - cy) / fy * depth
    xyz = torch.stack([x, y, depth], dim=1) - target_c[:, :, None, None]
    xyz = (xyz / xyz_scale_m).clamp(-XYZ_CLIP, XYZ_CLIP) * (depth > 0)[:, None]
    return torch.cat([rgb.permute(0, 3, 1, 2).float() / 255.0, xyz], dim=1)
