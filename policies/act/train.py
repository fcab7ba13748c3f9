"""Train ACT on demonstrations: AdamW (ACT's lr 1e-5, weight decay 1e-4, batch 8), a
constant learning rate as ACT's, the loss L1 + 10 KL.

Seeded: the initial weights, the batches, dropout and the CVAE's noise come from ``seed``
(dropout through torch's global generator, reseeded from the run's own every step);
with torch's deterministic algorithms on one thread the parameters are bit-identical
between runs. Restartable as PoseDP's training (``state_path``, insertbench.policies.posedp.train).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from insertbench.policies.act.config import ACTConfig, ACTTrainConfig
from insertbench.policies.act.data import ACTSamples, MeanStd, act_samples
from insertbench.policies.act.model import ACTModel
# The training-state file format is PoseDP's (weights, optimiser, generator, losses, seconds).
from insertbench.policies.posedp.train import _save_state, resume


@dataclass
class ACTNormalizers:
    proprio: MeanStd
    action: MeanStd

    def to_dict(self) -> dict:
        return {"proprio": self.proprio.to_dict(), "action": self.action.to_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "ACTNormalizers":
        return cls(MeanStd.from_dict(d["proprio"]), MeanStd.from_dict(d["action"]))


@dataclass
class ACTTrainResult:
    model: ACTModel  # eval mode
    normalizers: ACTNormalizers
    losses: np.ndarray  # per step: L1 + kl_weight KL
    seconds: float
    n_samples: int


def batch_tensors(samples: ACTSamples, idx: np.ndarray, config: ACTConfig, normalizers: ACTNormalizers):
    """-> (frames uint8 tensor, proprio, actions, is_pad) of the steps ``idx``, normalised."""
    actions, is_pad = samples.chunks(idx, config.chunk_size)
    return (torch.from_numpy(samples.frames[idx]),
            torch.as_tensor(normalizers.proprio.normalize(samples.proprio[idx]), dtype=torch.float32),
            torch.as_tensor(normalizers.action.normalize(actions), dtype=torch.float32),
            torch.from_numpy(is_pad))


def train_act(demos: Sequence, config: ACTConfig, train_config: ACTTrainConfig, progress: bool = True,
              desc: str = "train act", state_path: str | Path | None = None, save_every: int = 200) -> ACTTrainResult:
    samples = act_samples(demos, config)
    normalizers = ACTNormalizers(MeanStd.fit(samples.proprio), MeanStd.fit(samples.actions))
    n = len(samples)
    torch.manual_seed(train_config.seed)  # the initial weights
    generator = torch.Generator().manual_seed(train_config.seed)  # batches, the CVAE's noise, dropout's seeds
    model = ACTModel(config).train()
    optimizer = torch.optim.AdamW(model.parameters(), lr=train_config.lr, weight_decay=train_config.weight_decay)
    losses = np.empty(train_config.steps)
    run = {"config": config.to_dict(), "train_config": train_config.to_dict(), "normalizer": normalizers.to_dict()}
    parts = {"model": model, "optimizer": optimizer}
    state_path, first, seconds_before = resume(state_path, run, parts, generator, losses)
    start = time.perf_counter()
    bar = tqdm(range(first, train_config.steps), desc=desc, unit="step", disable=not progress,
               initial=first, total=train_config.steps)
    for step in bar:
        idx = torch.randint(0, n, (train_config.batch_size,), generator=generator).numpy()
        # Dropout draws from torch's global generator: seeded from ours every step, so that a
        # resumed run (ours restored from the state file) draws the same masks.
        torch.manual_seed(int(torch.randint(0, 2**62, (1,), generator=generator)))
        frames, proprio, actions, is_pad = batch_tensors(samples, idx, config, normalizers)
        loss, _ = model.loss(model.image_tensor(frames), proprio, actions, is_pad, train_config.kl_weight, generator)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        losses[step] = loss.item()
        bar.set_postfix(loss=f"{losses[max(0, step - 19):step + 1].mean():.4f}", refresh=False)
        if state_path is not None and (step + 1) % save_every == 0 and step + 1 < train_config.steps:
            _save_state(state_path, run, parts, generator, losses[:step + 1],
                        seconds_before + time.perf_counter() - start)
    return ACTTrainResult(model.eval(), normalizers, losses, seconds_before + time.perf_counter() - start, n)
