"""Train a pose diffusion model on demonstrations, top to bottom.

AdamW (the paper's lr 3e-4, batch 80), linear warm-up then cosine decay, an EMA of the
weights (diffusers' EMAModel with Diffusion Policy's warm-up, power 0.75) that becomes the
checkpoint. Seeded: the initial weights, the batches and the diffusion noise come from
``seed``; with torch's deterministic algorithms on one thread the parameters are
bit-identical between runs.

Restartable: with ``state_path`` the whole training state (weights, EMA, optimiser, lr
schedule, the generator, the losses so far) is written there every ``save_every`` steps, and
a run given a state file continues from it, bit-identical to a run never stopped.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from diffusers.optimization import get_scheduler
from diffusers.training_utils import EMAModel
from tqdm import tqdm

from insertbench.policies.posedp.config import PoseDPConfig, TrainConfig
from insertbench.policies.posedp.data import training_pairs
from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.posedp.normalizer import PoseNormalizer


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
          desc: str = "train", state_path: str | Path | None = None, save_every: int = 200) -> TrainResult:
    """``state_path``: where the training state goes every ``save_every`` steps; a run that
    finds one there continues it (it must have been started with the same config, training
    config and data)."""
    normalizer, obs, chunks = normalised_pairs(*training_pairs(demos, config.horizon))
    n = obs.shape[0]

    torch.manual_seed(train_config.seed)  # the initial weights
    model = PoseDiffusionModel(config).train()
    run = {"config": config.to_dict(), "train_config": train_config.to_dict(), "normalizer": normalizer.to_dict()}
    losses, seconds = fit(model, n, lambda idx: (obs[idx], chunks[idx]), train_config, run, progress, desc,
                          state_path, save_every)
    return TrainResult(model.eval(), normalizer, losses, seconds, n)


def normalised_pairs(obs: np.ndarray, chunks: np.ndarray) -> tuple[PoseNormalizer, torch.Tensor, torch.Tensor]:
    """The normaliser fitted to every pose of the pairs, and the pairs normalised (float32)."""
    normalizer = PoseNormalizer.fit(np.concatenate([obs, chunks.reshape(-1, 9)]))
    return (normalizer, torch.as_tensor(normalizer.normalize(obs), dtype=torch.float32),
            torch.as_tensor(normalizer.normalize(chunks), dtype=torch.float32))


def fit(model: PoseDiffusionModel, n: int, batch: Callable[[torch.Tensor], tuple], train_config: TrainConfig,
        run: dict, progress: bool = True, desc: str = "train", state_path: str | Path | None = None,
        save_every: int = 200) -> tuple[np.ndarray, float]:
    """The optimisation loop of any pose diffusion model: ``batch(idx)`` -> (obs, chunk) of
    the ``n`` training pairs ``idx``; ``run`` identifies the training for the state file.
    Leaves the EMA weights in ``model``, in eval mode; -> (losses per step, seconds)."""
    model.train()
    generator = torch.Generator().manual_seed(train_config.seed)  # batches and diffusion noise
    optimizer = torch.optim.AdamW(model.parameters(), lr=train_config.lr, betas=(0.95, 0.999),
                                  weight_decay=train_config.weight_decay)
    lr_schedule = get_scheduler("cosine", optimizer, num_warmup_steps=train_config.effective_warmup_steps,
                                num_training_steps=train_config.steps)
    ema = EMAModel(model.parameters(), decay=train_config.ema_decay, use_ema_warmup=True,
                   power=train_config.ema_power)

    losses = np.empty(train_config.steps)
    parts = {"model": model, "optimizer": optimizer, "lr_schedule": lr_schedule, "ema": ema}
    state_path, first, seconds_before = resume(state_path, run, parts, generator, losses)
    start = time.perf_counter()
    bar = tqdm(range(first, train_config.steps), desc=desc, unit="step", disable=not progress,
               initial=first, total=train_config.steps)
    for step in bar:
        idx = torch.randint(0, n, (train_config.batch_size,), generator=generator)
        loss = model.loss(*batch(idx), generator)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        lr_schedule.step()
        ema.step(model.parameters())
        losses[step] = loss.item()
        # Every step (drawn at tqdm's own pace): the bar never shows an old window's loss.
        bar.set_postfix(loss=f"{losses[max(0, step - 19):step + 1].mean():.4f}", refresh=False)
        if state_path is not None and (step + 1) % save_every == 0 and step + 1 < train_config.steps:
            _save_state(state_path, run, parts, generator, losses[:step + 1],
                        seconds_before + time.perf_counter() - start)
    seconds = seconds_before + time.perf_counter() - start
    ema.copy_to(model.parameters())
    model.eval()
    return losses, seconds


def resume(state_path: str | Path | None, run: dict, parts: dict, generator: torch.Generator,
           losses: np.ndarray) -> tuple[Path | None, int, float]:
    """-> (the state file, its folder made; the next step; the seconds so far): ``parts``, the
    generator and the losses restored from the file where there is one, else (.., 0, 0.0)."""
    if state_path is None:
        return None, 0, 0.0
    state_path = Path(state_path)
    state_path.parent.mkdir(parents=True, exist_ok=True)  # fail now, not at the first save
    if not state_path.exists():
        return state_path, 0, 0.0
    return state_path, *_load_state(state_path, run, parts, generator, losses)


def _save_state(path: Path, run: dict, parts: dict, generator: torch.Generator, losses: np.ndarray,
                seconds: float) -> None:
    state = {**run, "step": len(losses), "losses": torch.from_numpy(losses.copy()), "seconds": seconds,
             "generator": generator.get_state(), **{k: v.state_dict() for k, v in parts.items()}}
    partial = path.with_name(path.name + ".partial")  # a run killed while saving keeps the last state
    torch.save(state, partial)
    os.replace(partial, path)


def _load_state(path: Path, run: dict, parts: dict, generator: torch.Generator,
                losses: np.ndarray) -> tuple[int, float]:
    """Restore ``parts``, the generator and the losses from ``path``; -> (next step, seconds so far)."""
    state = torch.load(path, weights_only=True)
    for key, value in run.items():
        if state.get(key) != value:
            raise ValueError(f"{path} is the state of a training with a different {key} "
                             f"({state.get(key)} against {value}): delete it to start afresh")
    for key, part in parts.items():
        part.load_state_dict(state[key])
    generator.set_state(state["generator"])
    step = int(state["step"])
    losses[:step] = state["losses"].numpy()
    return step, float(state["seconds"])
