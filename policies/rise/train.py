"""Train the RISE-like model on demonstrations recorded with the pointcloud: PoseDP's
training loop (insertbench.policies.posedp.train.fit: AdamW, warm-up then cosine, EMA,
seeded, restartable) on (cloud, action chunk) pairs."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import torch

from insertbench.policies.posedp.config import TrainConfig
from insertbench.policies.posedp.train import TrainResult, fit
from insertbench.policies.rise.config import RiseConfig
from insertbench.policies.rise.data import training_pairs
from insertbench.policies.rise.model import RiseModel
from insertbench.policies.rise.normalizer import RiseNormalizer


def train(demos: Sequence, config: RiseConfig, train_config: TrainConfig, progress: bool = True,
          desc: str = "train rise", state_path: str | Path | None = None, save_every: int = 200) -> TrainResult:
    """-> ``TrainResult`` (its model a ``RiseModel``, its normaliser a ``RiseNormalizer``)."""
    clouds, chunks_np = training_pairs(demos, config.horizon)
    if clouds.shape[1] != config.n_points:
        raise ValueError(f"the demos' clouds hold {clouds.shape[1]} points, the config {config.n_points}")
    normalizer = RiseNormalizer.fit(clouds, chunks_np.reshape(-1, 9))
    points = torch.as_tensor(normalizer.normalize_points(clouds), dtype=torch.float32)
    chunks = torch.as_tensor(normalizer.actions.normalize(chunks_np), dtype=torch.float32)
    torch.manual_seed(train_config.seed)  # the initial weights
    model = RiseModel(config)
    run = {"config": config.to_dict(), "train_config": train_config.to_dict(), "normalizer": normalizer.to_dict()}
    losses, seconds = fit(model, points.shape[0], lambda idx: (points[idx], chunks[idx]), train_config, run, progress,
                          desc, state_path, save_every)
    return TrainResult(model, normalizer, losses, seconds, points.shape[0])

