"""Train RPDP (or RPDP w/ Cat) on ``pose+rgbd`` demonstrations with PoseDP's loop
(insertbench.policies.posedp.train.fit: AdamW, warm-up + cosine, EMA, seeded, restartable).

The image encoder starts from the pretrained weights of ``insertbench pretrain rgbd-encoder``
(policies/rpdp/pretrain.py) when given, from scratch otherwise. Each pair's goal crop is its
own demonstration's seated last frame; the checkpoint keeps the first demonstration's.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch

from insertbench.policies.posedp.config import TrainConfig
from insertbench.policies.posedp.train import TrainResult, fit, normalised_pairs
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.data import demo_frame, training_samples
from insertbench.policies.rpdp.model import RPDPModel
from insertbench.policies.rpdp.pretrain import load_encoder
from insertbench.policies.rpdp.rgbd import Frame


def train(demos: Sequence, config: RPDPConfig, train_config: TrainConfig, K_full: np.ndarray,
          pretrained: str | Path | None = None, progress: bool = True, desc: str = "train rpdp",
          state_path: str | Path | None = None, save_every: int = 200) -> tuple[TrainResult, Frame]:
    """-> (the result, as PoseDP's, with an ``RPDPModel``; the goal frame to store)."""
    obs_np, chunks_np, images = training_samples(demos, config.pose.horizon, K_full, config.crop_size)
    normalizer, obs, chunks = normalised_pairs(obs_np, chunks_np)
    n = obs.shape[0]

    torch.manual_seed(train_config.seed)  # the initial weights
    model = RPDPModel(config).train()
    if pretrained is not None:
        load_encoder(model.image_encoder, pretrained, config)
    run = {"config": config.to_dict(), "train_config": train_config.to_dict(), "normalizer": normalizer.to_dict(),
           "pretrained": None if pretrained is None else str(pretrained)}

    def batch(idx):
        return (obs[idx], *images.batch(idx, config.xyz_scale_m)), chunks[idx]

    losses, seconds = fit(model, n, batch, train_config, run, progress, desc, state_path, save_every)
    return TrainResult(model.eval(), normalizer, losses, seconds, n), demo_frame(demos[0], -1, K_full)
