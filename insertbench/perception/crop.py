"""RGBD crops around the objects, rendered directly (not cut out of a full frame), and point
clouds from the noisy depth.

The crop is the square, padded union of the projections of both objects' bounding boxes
at their *estimated* poses, clamped to the 640 x 480 image. It is rendered at ``size``
pixels by narrowing the camera's frustum to that square: a full software-rendered frame
costs 50-60 ms here, a 96 px crop about 3 ms.
"""

from __future__ import annotations

import mujoco
import numpy as np

from insertbench.perception.camera_render import FULL_H, FULL_W, CameraRenderer

PAD = 0.10  # square padding around the objects' projections


def crop_box(K: np.ndarray, corners_c: np.ndarray) -> tuple[float, float, float, float]:
    """(u0, v0, u1, v1) of the padded square around the projections of ``corners_c``
    (points in the OpenCV camera frame), clamped to the image."""
    uvw = corners_c @ K.T
    uv = uvw[:, :2] / np.maximum(uvw[:, 2:], 1e-6)
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    centre = (lo + hi) / 2
    half = (hi - lo).max() / 2 * (1 + PAD) + 1.0
    half = min(half, FULL_H / 2)  # a square no taller than the image
    cx = np.clip(centre[0], half, FULL_W - half)
    cy = np.clip(centre[1], half, FULL_H - half)
    return (cx - half, cy - half, cx + half, cy + half)


class CropRenderer(CameraRenderer):
    """RGB and metric depth of a sub-square of the front camera's image, rendered at
    ``size`` x ``size`` pixels by narrowing its frustum (insertbench.perception.camera_render)."""

    def __init__(self, m: mujoco.MjModel, camera_id: int, size: int):
        super().__init__(m, size, size)
        self.camera_id, self.size = camera_id, size

    def render(self, d: mujoco.MjData, box) -> tuple[np.ndarray, np.ndarray]:
        """(rgb uint8 (S, S, 3), depth float32 metres (S, S)) of ``box``."""
        return self.render_camera(d, self.camera_id, box)


def crop_intrinsics(K: np.ndarray, box, size: int) -> np.ndarray:
    """Pinhole matrix of the crop rendered at ``size`` pixels."""
    u0, v0, u1, _ = box
    s = size / (u1 - u0)
    return np.array([[K[0, 0] * s, 0.0, (K[0, 2] - u0) * s], [0.0, K[1, 1] * s, (K[1, 2] - v0) * s], [0, 0, 1.0]])


def noisy_depth(depth: np.ndarray, sigma_a: float, sigma_b: float, edge_dropout: float,
                rng: np.random.Generator) -> np.ndarray:
    """Depth noise growing with distance, sigma = a + b z^2 (m), and dropout (0) at depth edges."""
    if sigma_a == 0 and sigma_b == 0 and edge_dropout == 0:
        return depth
    noisy = depth + rng.normal(0.0, 1.0, depth.shape).astype(np.float32) * (sigma_a + sigma_b * depth**2)
    if edge_dropout > 0:
        gy, gx = np.gradient(depth)
        edge = np.hypot(gx, gy) > 0.005  # a 5 mm step between neighbouring pixels
        noisy[edge & (rng.random(depth.shape) < edge_dropout)] = 0.0
    return noisy.astype(np.float32)


def point_cloud(depth: np.ndarray, K_crop: np.ndarray, n_points: int, rng: np.random.Generator,
                boxes=(), margin: float = 0.005) -> np.ndarray:
    """(n_points, 3) float32 points in the camera frame (OpenCV) from the valid depth pixels,
    kept where they fall inside one of ``boxes`` (``(T_c_o, corners_o)``: an object's pose
    and the 8 corners of its bounding box, grown by ``margin``), randomly subsampled (with
    repetition if there are too few). No point left: zeros."""
    v, u = np.nonzero(depth > 0)
    z = depth[v, u]
    pts = np.stack([(u + 0.5 - K_crop[0, 2]) / K_crop[0, 0] * z, (v + 0.5 - K_crop[1, 2]) / K_crop[1, 1] * z, z], 1)
    if boxes:
        keep = np.zeros(len(pts), bool)
        for T_c_o, corners in boxes:
            local = (pts - T_c_o[:3, 3]) @ T_c_o[:3, :3]
            keep |= np.all((local >= corners.min(0) - margin) & (local <= corners.max(0) + margin), axis=1)
        pts = pts[keep]
    if len(pts) == 0:
        return np.zeros((n_points, 3), np.float32)
    return pts[rng.choice(len(pts), size=n_points, replace=len(pts) < n_points)].astype(np.float32)
