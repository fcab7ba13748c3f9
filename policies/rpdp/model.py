"""RPDP's model: PoseDP's ``PoseDiffusionModel`` (disentangled pose encoder, conditional U-Net,
DDIM, the sampler) with its conditioning hook (``condition``) extended by the goal-conditioned
RGBD encoder and a fusion. Nothing of PoseDP is copied: the U-Net is conditioned on
f_fusion instead of f_pose, and everything else is PoseDP's own code.

An observation batch is ``(pose9, current, goal)``: the normalised (B, 9) relative pose and
the (B, 6, S, S) current and goal crops (policies/rpdp/rgbd.py).
"""

from __future__ import annotations

import torch

from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.fusion import ConcatFusion, GatedFusion
from insertbench.policies.rpdp.image_encoder import GoalConditionedRGBDEncoder


class RPDPModel(PoseDiffusionModel):
    def __init__(self, config: RPDPConfig):
        super().__init__(config.pose)  # self.config stays PoseDP's (horizon, steps, ... as PoseDP)
        self.rpdp_config = config
        self.image_encoder = GoalConditionedRGBDEncoder(config)
        f = config.pose.feature_dim
        self.fusion = (GatedFusion(f, config.image_dim) if config.fusion == "prgf"
                       else ConcatFusion(f, config.image_dim, config.image_feature_dim))

    def condition(self, obs) -> torch.Tensor:
        pose9, current, goal = obs
        return self.fusion(self.encoder(pose9), self.image_encoder(current, goal))

    def mean_gate(self) -> torch.Tensor | None:
        """(B,) mean of the PRGF gate W_g over its 128 channels at the last ``condition``
        (None for the concatenation)."""
        gate = self.fusion.last_gate
        return None if gate is None else gate.mean(dim=-1)
