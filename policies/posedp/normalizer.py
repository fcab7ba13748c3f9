"""Pose normaliser: translation min-max scaled to [-1, 1] per axis from the dataset, R6D
left as it is (its components already lie in [-1, 1]).

One normaliser serves the observation and the predicted chunk: both are relative poses
T_t^s. It is an explicit object, saved with the checkpoint as plain numbers (``to_dict``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# An axis whose range is below this (m) is constant in the data: it maps to 0 instead of
# dividing by a near-zero range (as Diffusion Policy's range_eps).
RANGE_EPS_M = 1e-6


@dataclass(frozen=True)
class PoseNormalizer:
    translation_min: tuple[float, float, float]
    translation_max: tuple[float, float, float]

    def __post_init__(self):
        lo, hi = np.asarray(self.translation_min, float), np.asarray(self.translation_max, float)
        if lo.shape != (3,) or hi.shape != (3,) or not (np.isfinite(lo).all() and np.isfinite(hi).all()):
            raise ValueError(f"translation bounds must be 3 finite values each, got {lo}, {hi}")
        if (hi < lo).any():
            raise ValueError(f"translation_max {hi} is below translation_min {lo}")

    @classmethod
    def fit(cls, poses9: np.ndarray) -> "PoseNormalizer":
        """From every relative pose of the dataset, (..., 9)."""
        poses9 = np.asarray(poses9, dtype=float)
        if poses9.shape[-1] != 9 or poses9.size == 0:
            raise ValueError(f"expected a non-empty (..., 9) array of poses, got shape {poses9.shape}")
        t = poses9[..., :3].reshape(-1, 3)
        return cls(tuple(t.min(0).tolist()), tuple(t.max(0).tolist()))

    def _scale_offset(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = np.asarray(self.translation_min), np.asarray(self.translation_max)
        span = hi - lo
        constant = span < RANGE_EPS_M
        scale = np.where(constant, 1.0, 2.0 / np.where(constant, 1.0, span))
        offset = np.where(constant, -0.5 * (lo + hi), -1.0 - scale * lo)
        return scale, offset

    def normalize(self, poses9: np.ndarray) -> np.ndarray:
        x = np.array(poses9, dtype=float)
        scale, offset = self._scale_offset()
        x[..., :3] = x[..., :3] * scale + offset
        return x

    def unnormalize(self, x: np.ndarray) -> np.ndarray:
        poses9 = np.array(x, dtype=float)
        scale, offset = self._scale_offset()
        poses9[..., :3] = (poses9[..., :3] - offset) / scale
        return poses9

    def to_dict(self) -> dict:
        return {"translation_min": list(self.translation_min), "translation_max": list(self.translation_max)}

    @classmethod
    def from_dict(cls, d: dict) -> "PoseNormalizer":
        return cls(tuple(d["translation_min"]), tuple(d["translation_max"]))
