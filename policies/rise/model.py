"""The RISE-like model: the point-cloud encoder (insertbench.policies.rise.encoder)
conditioning PoseDP's diffusion head (conditional U-Net + DDIM, sample prediction,
insertbench.policies.posedp.model) over a chunk of absolute end-effector poses."""

from __future__ import annotations

from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.rise.config import RiseConfig
from insertbench.policies.rise.encoder import PointCloudEncoder


class RiseModel(PoseDiffusionModel):
    """``loss(points, chunk)`` / ``sample(points)`` with points (B, n_points, 3) and chunks
    (B, h, 9), both normalised (insertbench.policies.rise.normalizer)."""

    def __init__(self, config: RiseConfig):
        super().__init__(config, encoder=PointCloudEncoder(config))
