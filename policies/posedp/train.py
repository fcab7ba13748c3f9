"""Train a pose diffusion model on demonstrations, top to bottom.

AdamW (the paper's lr 3e-4, batch 80), linear warm-up then cosine decay, an EMA of the
weights (diffusers' EMAModel with Diffusion Policy's warm-up, power 0.75) that becomes the
checkpoint. Seeded: the initial weights, the batches and the diffusion noise come from
``seed``; with torch's deterministic algorithms on one thread the parameters are
bit-identical between runs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch
from diffusers.optimization import get_scheduler
from diffusers.training_utils import EMAModel
from tqdm import tqdm

from policies.posedp.config import PoseDPConfig, TrainConfig
from policies.posedp.data import training_pairs
from policies.posedp.model import PoseDiffusionModel
from policies.posedp.normalizer import PoseNormalizer


@dataclass
class TrainResult:
    model: PoseDiffusionModel  # EMA weights, eval mode
    normalizer: PoseNormalizer
    losses: np.ndarray  # per step, of the raw (not EMA) model
    seconds: float
    n_samples: int


def steps_for_epochs(epochs: float, n_samples: int, batch_size: int) -> int:
    """Optimiser steps that show the data ``epochs`` times on average (the paper counts epochs)."""
    return max(1, math.ceil(epochs * n_samples / batch_size))


def train(demos: Sequence, config: PoseDPConfig, train_config: TrainConfig, progress: bool = True,
          desc: str = "train") -> TrainResult:
    obs_np, chunks_np = training_pairs(demos, config.horizon)
    normalizer = PoseNormalizer.fit(np.concatenate([obs_np, chunks_np.reshape(-1, 9)]))
    obs = torch.as_tensor(normalizer.normalize(obs_np), dtype=torch.float32)
    chunks = torch.as_tensor(normalizer.normalize(chunks_np), dtype=torch.float32)
    n = obs.shape[0]

    torch.manual_seed(train_config.seed)  # the initial weights
    generator = torch.Generator().manual_seed(train_config.seed)  # batches and diffusion noise
    model = PoseDiffusionModel(config).train()
    optimizer = torch.optim.AdamW(model.parameters(), lr=train_config.lr, betas=(0.95, 0.999),
                                  weight_decay=train_config.weight_decay)
    lr_schedule = get_scheduler("cosine", optimizer, num_warmup_steps=train_config.effective_warmup_steps,
                                num_training_steps=train_config.steps)
    ema = EMAModel(model.parameters(), decay=train_config.ema_decay, use_ema_warmup=True,
                   power=train_config.ema_power)

    losses = np.empty(train_config.steps)
    start = time.perf_counter()
    bar = tqdm(range(train_config.steps), desc=desc, unit="step", disable=not progress)
    for step in bar:
        idx = torch.randint(0, n, (train_config.batch_size,), generator=generator)
        loss = model.loss(obs[idx], chunks[idx], generator)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        lr_schedule.step()
        ema.step(model.parameters())
        losses[step] = loss.item()
        if step % 20 == 0:
            bar.set_postfix(loss=f"{losses[max(0, step - 19):step + 1].mean():.4f}")
    seconds = time.perf_counter() - start
    ema.copy_to(model.parameters())
    return TrainResult(model.eval(), normalizer, losses, seconds, n)
