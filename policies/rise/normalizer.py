"""The RISE-like baseline's normaliser: the point cloud shifted and scaled by one factor
(its shape kept: the set abstraction's neighbourhoods are Euclidean), the action chunk
as PoseDP's poses (translation min-max to [-1, 1], R6D as it is).

The points' centre and scale come from the training clouds: the midpoint of their
bounding box and half its longest side, so that they span [-1, 1] along that side. A
cloud that is all zeros (the env's "no point left", insertbench.perception.crop) is left
out of the fit: the camera origin is no point of the scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from insertbench.policies.posedp.normalizer import RANGE_EPS_M, PoseNormalizer


@dataclass(frozen=True)
class RiseNormalizer:
    points_center: tuple[float, float, float]
    points_scale: float  # m per normalised unit
    actions: PoseNormalizer

    def __post_init__(self):
        c = np.asarray(self.points_center, float)
        if c.shape != (3,) or not np.isfinite(c).all():
            raise ValueError(f"points_center must be 3 finite values, got {self.points_center}")
        if not (np.isfinite(self.points_scale) and self.points_scale > 0):
            raise ValueError(f"points_scale must be positive, got {self.points_scale}")

    @classmethod
    def fit(cls, clouds: np.ndarray, actions: np.ndarray) -> "RiseNormalizer":
        """From every training cloud (n, N, 3) and every demonstrated action (..., 9)."""
        clouds = np.asarray(clouds, dtype=float)
        if clouds.ndim != 3 or clouds.shape[-1] != 3:
            raise ValueError(f"expected (n, N, 3) point clouds, got shape {clouds.shape}")
        seen = clouds[np.any(clouds != 0, axis=(1, 2))]
        if len(seen) == 0:
            raise ValueError("every training point cloud is empty (all zeros): nothing to fit")
        lo, hi = seen.reshape(-1, 3).min(0), seen.reshape(-1, 3).max(0)
        scale = max(float((hi - lo).max()) / 2, RANGE_EPS_M)
        return cls(tuple(((lo + hi) / 2).tolist()), scale, PoseNormalizer.fit(actions))

    def normalize_points(self, clouds: np.ndarray) -> np.ndarray:
        """(..., 3) points (m) -> float32 (a training set's clouds are large)."""
        center = np.asarray(self.points_center, dtype=np.float32)
        return (np.asarray(clouds, dtype=np.float32) - center) / np.float32(self.points_scale)

    def to_dict(self) -> dict:
        return {"points_center": list(self.points_center), "points_scale": self.points_scale,
                "actions": self.actions.to_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "RiseNormalizer":
        return cls(tuple(d["points_center"]), float(d["points_scale"]), PoseNormalizer.from_dict(d["actions"]))
