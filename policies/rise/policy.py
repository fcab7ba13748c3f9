"""The RISE-like baseline as an InsertBench policy (insertbench.harness.protocol): from the
front camera's point cloud alone (no pose, no proprioception, as RISE) predict a chunk of
h absolute end-effector targets, execute the first ``n_action_steps`` of them one per
control step, predict again.

Batched as PoseDP: ``reset_batch`` seeds one sampler generator per slot from its
``task_info.seed``; ``act_batch`` samples the chunks of all slots that need one in one
call, each from its own generator's noise.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np
import torch

from insertbench import se3
from insertbench.harness.protocol import TaskInfo
from insertbench.policies.posedp.policy import (PerTaskPolicy, checkpoint_env_id, episode_generators, load_file_or_folder,
                                               training_record)
from insertbench.policies.rise.checkpoint import load_checkpoint
from insertbench.policies.rise.model import RiseModel
from insertbench.policies.rise.normalizer import RiseNormalizer


class RisePolicy:
    """One model; with ``env_id`` (its training task) it refuses episodes of any other task."""

    observations = ("pointcloud",)

    def __init__(self, model: RiseModel, normalizer: RiseNormalizer, n_action_steps: int | None = None,
                 num_inference_steps: int | None = None, seed: int = 0, env_id: str | None = None):
        overrides = {"n_action_steps": n_action_steps, "num_inference_steps": num_inference_steps}
        # replace() re-runs RiseConfig's checks on the overridden values.
        cfg = dataclasses.replace(model.config, **{k: v for k, v in overrides.items() if v is not None})
        self.model, self.normalizer, self.env_id = model.eval(), normalizer, env_id
        self.training: dict | None = None  # how it was trained (protocol; set from the checkpoint by _load_one)
        self.n_action_steps, self.num_inference_steps = cfg.n_action_steps, cfg.num_inference_steps
        self.generator = torch.Generator().manual_seed(seed)  # for predict_actions outside episodes
        self.episode_generators: list[torch.Generator] = []
        self.queues: list[list[np.ndarray]] = [[]]

    def reset(self, task_info: TaskInfo) -> None:
        self.reset_batch([task_info])

    def reset_batch(self, task_infos: list[TaskInfo]) -> None:
        self.episode_generators = episode_generators(task_infos, self.env_id)
        self.queues = [[] for _ in task_infos]

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        return self.act_batch([obs])[0]

    def act_batch(self, observations: list[dict[str, np.ndarray] | None]) -> np.ndarray:
        """(B, 9) actions; NaN rows for slots whose observation is None (ended)."""
        if len(observations) != len(self.queues):
            raise ValueError(f"{len(observations)} observations for {len(self.queues)} slots (reset_batch first)")
        need = [i for i, obs in enumerate(observations) if obs is not None and not self.queues[i]]
        if need:
            clouds = np.stack([np.asarray(observations[i]["pointcloud"]) for i in need])
            chunks = self.predict_actions(clouds, [self.episode_generators[i] for i in need])
            for i, chunk in zip(need, chunks, strict=True):
                self.queues[i] = list(chunk[: self.n_action_steps])
        return np.stack([np.full(9, np.nan) if obs is None else queue.pop(0)
                         for queue, obs in zip(self.queues, observations)])

    def predict_actions(self, clouds: np.ndarray, generators: list[torch.Generator] | None = None) -> np.ndarray:
        """(B, n_points, 3) clouds (camera frame, m) -> (B, h, 9) end-effector targets (base
        frame, m + orthonormal R6D): the start noise of row b from ``generators[b]``, or all
        of it from ``self.generator``."""
        clouds = np.asarray(clouds)
        n = self.model.config.n_points
        if clouds.ndim != 3 or clouds.shape[1:] != (n, 3):
            raise ValueError(f"expected (B, {n}, 3) point clouds (the model's n_points), got {clouds.shape}")
        x = torch.as_tensor(self.normalizer.normalize_points(clouds))
        with torch.inference_mode():
            noise = self.model.start_noise(x.shape[0], self.generator if generators is None else generators)
            chunk = self.model.denoise_from(x, noise, self.num_inference_steps)
        poses = self.normalizer.actions.unnormalize(chunk.double().numpy())
        return se3.pose_to_pose9(se3.pose9_to_pose(poses))  # the R6D the env decodes, written out


def _load_one(path: Path, n_action_steps: int | None, num_inference_steps: int | None) -> RisePolicy:
    model, normalizer, doc = load_checkpoint(path)
    policy = RisePolicy(model, normalizer, n_action_steps, num_inference_steps, env_id=checkpoint_env_id(doc))
    policy.training = training_record(doc)
    return policy


def make_policy(checkpoint: str | None = None, n_action_steps: int | None = None,
                num_inference_steps: int | None = None) -> RisePolicy | PerTaskPolicy:
    """Factory of the RISE-like baseline (entry point ``rise``): a checkpoint from
    ``insertbench train rise``, or a folder of them (one model per task)."""
    return load_file_or_folder(
        checkpoint, functools.partial(_load_one, n_action_steps=n_action_steps, num_inference_steps=num_inference_steps),
        "the RISE-like policy", "rise")
