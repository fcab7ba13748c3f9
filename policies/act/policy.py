"""ACT as an InsertBench policy (insertbench.harness.protocol): every step, predict a chunk
of ``chunk_size`` absolute end-effector targets from the front and wrist frames and the
reported ``ee_pose``, and act on the temporal ensemble of every chunk that covers the step
(ACT's; or, with ``temporal_ensemble=False``, execute ``n_action_steps`` of each chunk).

The ensemble averages the 9-vectors (position and R6D), weights exp(-m i) with i = 0 for
the oldest chunk (m = 0.01, ACT's), then makes the R6D part a rotation again (Gram-Schmidt).
Inference is deterministic (z = 0, no dropout), so no episode randomness is drawn.

It implements the batched protocol: ``act_batch`` runs the network once for every slot
that needs a chunk; each slot keeps its own chunks.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import torch

from insertbench import se3
from insertbench.harness.protocol import TaskInfo
from insertbench.policies.act.checkpoint import load_act_checkpoint
from insertbench.policies.act.config import PROPRIO_KEY
from insertbench.policies.act.model import ACTModel
from insertbench.policies.act.train import ACTNormalizers
from insertbench.policies.posedp.policy import (PerTaskPolicy, checkpoint_env_id, load_file_or_folder, refuse_other_tasks,
                                               training_record)


class _Slot:
    """One episode's step count and the chunks predicted so far that still cover a step."""

    def __init__(self):
        self.t = 0
        self.chunks: list[tuple[int, np.ndarray]] = []  # (step predicted at, (k, 9) targets), oldest first


class ACTPolicy:
    """One model; with ``env_id`` (the task it was trained on) it refuses episodes of any other."""

    def __init__(self, model: ACTModel, normalizers: ACTNormalizers, env_id: str | None = None,
                 temporal_ensemble: bool | None = None, n_action_steps: int | None = None):
        overrides = {"temporal_ensemble": temporal_ensemble, "n_action_steps": n_action_steps}
        # replace() re-runs ACTConfig's checks on the overridden values.
        self.config = dataclasses.replace(model.config, **{k: v for k, v in overrides.items() if v is not None})
        self.model, self.normalizers, self.env_id = model.eval(), normalizers, env_id
        self.observations = self.config.observations
        self.training: dict | None = None  # how it was trained (protocol; set from the checkpoint by _load_one)
        self.slots: list[_Slot] = []

    def reset(self, task_info: TaskInfo) -> None:
        self.reset_batch([task_info])

    def reset_batch(self, task_infos: list[TaskInfo]) -> None:
        refuse_other_tasks(self.env_id, task_infos)
        self.slots = [_Slot() for _ in task_infos]

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        return self.act_batch([obs])[0]

    def act_batch(self, observations: list[dict[str, np.ndarray] | None]) -> np.ndarray:
        if len(observations) != len(self.slots):
            raise ValueError(f"{len(observations)} observations for {len(self.slots)} episodes: call reset_batch first")
        k, every = self.config.chunk_size, 1 if self.config.temporal_ensemble else self.config.n_action_steps
        need = [i for i, obs in enumerate(observations) if obs is not None and self.slots[i].t % every == 0]
        if need:
            chunks = self.predict_chunks([observations[i] for i in need])
            for i, chunk in zip(need, chunks):
                slot = self.slots[i]
                slot.chunks = [c for c in slot.chunks if slot.t - c[0] < k] if self.config.temporal_ensemble else []
                slot.chunks.append((slot.t, chunk))
        actions = np.zeros((len(observations), 9))
        for i, obs in enumerate(observations):
            if obs is None:
                continue
            slot = self.slots[i]
            steps = [(slot.t - t0, chunk) for t0, chunk in slot.chunks if slot.t - t0 < k]
            targets = np.stack([chunk[j] for j, chunk in steps])
            weights = np.exp(-self.config.ensemble_m * np.arange(len(targets)))  # oldest first
            mean = weights @ targets / weights.sum()
            actions[i] = se3.pose_to_pose9(se3.pose9_to_pose(mean))  # R6D back onto a rotation
            slot.t += 1
        return actions

    def predict_chunks(self, observations: list[dict[str, np.ndarray]]) -> np.ndarray:
        """(B, chunk_size, 9) absolute end-effector targets (m + R6D, not yet orthonormalised)."""
        keys = [f"{c}_rgb" for c in self.config.cameras]
        frames = torch.from_numpy(np.stack([np.stack([np.asarray(o[k]) for k in keys]) for o in observations]))
        proprio = np.stack([np.asarray(o[PROPRIO_KEY], dtype=float) for o in observations])
        with torch.inference_mode():
            x = self.model.image_tensor(frames)
            p = torch.as_tensor(self.normalizers.proprio.normalize(proprio), dtype=torch.float32)
            out = self.model(x, p)
        return self.normalizers.action.unnormalize(out.double().numpy())


def _load_one(path: Path, **overrides) -> ACTPolicy:
    model, normalizers, doc = load_act_checkpoint(path)
    policy = ACTPolicy(model, normalizers, env_id=checkpoint_env_id(doc), **overrides)
    policy.training = training_record(doc)
    return policy


def make_policy(checkpoint: str | None = None, temporal_ensemble: bool | None = None,
                n_action_steps: int | None = None) -> ACTPolicy | PerTaskPolicy:
    """Factory of ACT (entry point ``act``): a checkpoint from ``insertbench train act``, or a
    folder of them (one per task, each file's ``training.env_id``)."""
    overrides = {"temporal_ensemble": temporal_ensemble, "n_action_steps": n_action_steps}
    return load_file_or_folder(checkpoint, lambda file: _load_one(file, **overrides), "ACT", "act")
