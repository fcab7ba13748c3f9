"""PoseDP as an InsertBench policy (insertbench.harness.protocol): predict the next h
relative poses T_t^s from the observed one, execute n of them through the harness's
Algorithm-1 executor, predict again.

It implements the batched protocol too: ``reset_batch`` gives every episode (slot) its own
sampler generator seeded from its ``task_info.seed``, and ``act_batch`` samples the chunks
of all the slots that need one in one U-Net call, each from its own generator's noise.
``reset`` / ``act`` are the batch of one.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np
import torch

from insertbench.harness.executor import RelPoseExecutor, SettleConfig, settle_for
from insertbench.harness.protocol import TaskInfo
from insertbench.policies.posedp.checkpoint import load_checkpoint
from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.posedp.normalizer import PoseNormalizer

BACKENDS = ("torch", "onnx")  # what runs the sampler (ONNX Runtime: the optional extra "onnx")


def episode_generators(task_infos: list[TaskInfo], env_id: str | None) -> list[torch.Generator]:
    """One sampler generator per episode, seeded from its ``task_info.seed``, after checking
    that every episode is of ``env_id``, the task the checkpoint was trained on (None: any)."""
    refuse_other_tasks(env_id, task_infos)
    return [torch.Generator().manual_seed(t.seed) for t in task_infos]


class PoseDiffusionPolicy:
    """One model. With ``env_id`` (the task it was trained on) it refuses episodes of any
    other task: a USB-C model run on the plug task would be a silently wrong result."""

    observations = RelPoseExecutor.observations

    def __init__(self, model: PoseDiffusionModel, normalizer: PoseNormalizer, n_action_steps: int | None = None,
                 num_inference_steps: int | None = None, seed: int = 0, env_id: str | None = None,
                 backend: str = "torch", settle: SettleConfig | None = None):
        overrides = {"n_action_steps": n_action_steps, "num_inference_steps": num_inference_steps}
        # replace() re-runs PoseDPConfig's checks on the overridden values.
        cfg = dataclasses.replace(model.config, **{k: v for k, v in overrides.items() if v is not None})
        self.model = model.eval()
        self.normalizer = normalizer
        self.num_inference_steps = cfg.num_inference_steps
        self.env_id = env_id
        self.training: dict | None = None  # how it was trained (protocol; set from the checkpoint by _load_one)
        if backend not in BACKENDS:
            raise ValueError(f"unknown backend {backend!r}; expected one of {BACKENDS}")
        self.backend = backend
        # The sampler from start noise: torch, or its ONNX Runtime export (policies/posedp/onnx_sampler.py).
        if backend == "onnx":
            from insertbench.policies.posedp.onnx_sampler import OnnxSampler

            self._denoise = OnnxSampler(self.model, self.num_inference_steps)
        else:
            self._denoise = lambda obs, noise: self.model.denoise_from(obs, noise, self.num_inference_steps)
        self.generator = torch.Generator().manual_seed(seed)  # for predict_chunk outside episodes
        self.episode_generators: list[torch.Generator] = []  # one per slot, seeded by reset_batch
        self.executor = RelPoseExecutor(n_action_steps=cfg.n_action_steps, predict_batch=self._predict_slots,
                                        settle=settle)
        self.observations = self.executor.observations  # joint_pos too when settling

    def reset(self, task_info: TaskInfo) -> None:
        self.reset_batch([task_info])

    def reset_batch(self, task_infos: list[TaskInfo]) -> None:
        self.episode_generators = episode_generators(task_infos, self.env_id)
        self.executor.reset(task_infos[0], n_slots=len(task_infos))

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        return self.act_batch([obs])[0]

    def act_batch(self, observations: list[dict[str, np.ndarray] | None]) -> np.ndarray:
        return self.executor.act_batch(observations)

    def _predict_slots(self, slots: list[int], observations: list[dict]) -> np.ndarray:
        return self.predict(observations, [self.episode_generators[i] for i in slots])

    def predict_chunk(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """(h, 9) future relative poses (translation m + R6D) from ``obs["rel_pose"]``."""
        return self.predict([obs])[0]

    def predict_rel_poses(self, rel_poses: np.ndarray, generators: list[torch.Generator] | None = None) -> np.ndarray:
        """(B, 9) observed relative poses -> (B, h, 9) predicted chunks: the start noise of row
        b from ``generators[b]``, or all of it from ``self.generator``."""
        return self.predict([{"rel_pose": r} for r in np.asarray(rel_poses, dtype=float)], generators)

    def predict(self, observations: list[dict], generators: list[torch.Generator] | None = None) -> np.ndarray:
        """B observations -> (B, h, 9) predicted chunks (start noise as ``predict_rel_poses``)."""
        x = self.model_input(observations)
        with torch.inference_mode():
            noise = self.model.start_noise(len(observations), self.generator if generators is None else generators)
            chunk = self._denoise(x, noise)
        return self.normalizer.unnormalize(chunk.double().numpy())

    def model_input(self, observations: list[dict]):
        """What the model conditions on (``PoseDiffusionModel.condition``): the normalised
        (B, 9) relative poses. A policy that sees more overrides it (insertbench.policies.rpdp)."""
        rel_poses = np.stack([np.asarray(obs["rel_pose"], dtype=float) for obs in observations])
        return torch.as_tensor(self.normalizer.normalize(rel_poses), dtype=torch.float32)


def refuse_other_tasks(env_id: str | None, task_infos: list[TaskInfo]) -> None:
    """ValueError for an episode of a task other than ``env_id``, the one a checkpoint was
    trained on (None: any task)."""
    for task_info in task_infos:
        if env_id is not None and task_info.env_id != env_id:
            raise ValueError(f"this checkpoint was trained on {env_id}, not {task_info.env_id}: pass a "
                             f"folder with one checkpoint per task (docs/policies.md)")


def checkpoint_env_id(doc: dict) -> str | None:
    """The task a checkpoint was trained on (``training.env_id``, written by ``insertbench train``)."""
    return doc.get("training", {}).get("env_id")


# What `insertbench train` records of its run that is an outcome, not a setting of the method.
TRAINING_OUTCOMES = ("seconds", "final_loss", "torch_threads")


def training_record(doc: dict) -> dict | None:
    """The policy's ``training`` (insertbench.harness.protocol) from a checkpoint's document:
    how it was trained, without the run's outcomes; None where the seed is not recorded."""
    training = doc.get("training", {})
    if "seed" not in training:
        return None
    return {k: v for k, v in training.items() if k not in TRAINING_OUTCOMES}


class PerTaskPolicy:
    """One trained model per task, as the paper trains them: a folder of checkpoints, the one
    trained on ``task_info.env_id`` acting in each episode."""

    observations = RelPoseExecutor.observations

    def __init__(self, policies: dict[str, PoseDiffusionPolicy], source: str):
        self.policies, self.source = policies, source
        first = next(iter(policies.values()))
        self.observations = first.observations  # all load with the same execution
        # What an image policy declares (insertbench.policies.rpdp), the same for every task's.
        self.crop_size = getattr(first, "crop_size", None)
        self.privileged = getattr(first, "privileged", False)
        if any((getattr(p, "crop_size", None), getattr(p, "privileged", False)) != (self.crop_size, self.privileged)
               for p in policies.values()):
            raise ValueError(f"the checkpoints in {source} differ in crop size or privilege: one run needs one of each")
        self.active: PoseDiffusionPolicy | None = None
        self.training = _per_task_training(policies, source)

    def reset(self, task_info: TaskInfo) -> None:
        if task_info.env_id not in self.policies:
            raise ValueError(f"{self.source} holds no checkpoint trained on {task_info.env_id} "
                             f"(it has {sorted(self.policies)})")
        self.active = self.policies[task_info.env_id]
        self.active.reset(task_info)

    def reset_batch(self, task_infos: list[TaskInfo]) -> None:
        """A batch is of one task (the harness's batches are)."""
        tasks = {t.env_id for t in task_infos}
        if len(tasks) != 1:
            raise ValueError(f"a batch of episodes of several tasks {sorted(tasks)}: one model acts per batch")
        self.reset(task_infos[0])
        self.active.reset_batch(task_infos)

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        return self.act_batch([obs])[0]

    def act_batch(self, observations: list[dict[str, np.ndarray] | None]) -> np.ndarray:
        if self.active is None:
            raise RuntimeError("act() before reset()")
        return self.active.act_batch(observations)


def _per_task_training(policies: dict[str, PoseDiffusionPolicy], source: str) -> dict | None:
    """One ``training`` for a folder: its seed (one for all files: a results file is one
    training seed) and each task's record without it; None where no file records a seed."""
    seeds = {p.training["seed"] if p.training else None for p in policies.values()}
    if len(seeds) > 1:
        raise ValueError(f"{source} holds checkpoints of several training seeds {sorted(seeds, key=str)}: "
                         "evaluate one seed per run (the leaderboard pools the runs)")
    seed = seeds.pop()
    if seed is None:
        return None
    return {"seed": seed, "tasks": {env_id: {k: v for k, v in p.training.items() if k != "seed"}
                                    for env_id, p in sorted(policies.items())}}


def _load_one(path: Path, encoder: str, n_action_steps: int | None, num_inference_steps: int | None,
              backend: str, settle: SettleConfig | None) -> PoseDiffusionPolicy:
    model, normalizer, doc = load_checkpoint(path)
    if model.config.encoder != encoder:
        raise ValueError(f"{path} holds a model with the {model.config.encoder!r} pose encoder, "
                         f"not {encoder!r}: load it with the policy it was trained as")
    policy = PoseDiffusionPolicy(model, normalizer, n_action_steps, num_inference_steps,
                                 env_id=checkpoint_env_id(doc), backend=backend, settle=settle)
    policy.training = training_record(doc)
    return policy


def load_policy(checkpoint: str | None, encoder: str, n_action_steps: int | None = None,
                num_inference_steps: int | None = None, backend: str = "torch",
                execution: str = "stream") -> PoseDiffusionPolicy | PerTaskPolicy:
    """A trained checkpoint (.safetensors from ``insertbench train``) -> policy, checking that
    it holds a model with ``encoder``; a folder of them -> one model per task (each file's
    ``training.env_id``; two files for one task are refused). ``n_action_steps`` /
    ``num_inference_steps`` override the checkpoints' (8 and 10 by default); ``backend``
    runs the sampler on torch or ONNX Runtime (``BACKENDS``); ``execution`` is ``"stream"``
    or ``"settle"`` (step-and-settle, insertbench.harness.executor)."""
    settle = settle_for(execution)
    return load_file_or_folder(
        checkpoint, lambda file: _load_one(file, encoder, n_action_steps, num_inference_steps, backend, settle),
        "a pose diffusion policy", "posedp|spot")


def load_file_or_folder(checkpoint: str | None, load_one, what: str, trained_by: str) -> PoseDiffusionPolicy | PerTaskPolicy:
    """``load_one(path)`` of a checkpoint file, or of every ``*.safetensors`` in a folder, one
    per task (each file's ``training.env_id``; two files for one task are refused). ``what``
    and ``trained_by`` (``insertbench train`` policy names) word the error without one."""
    if checkpoint is None:
        raise ValueError(f"{what} needs a trained checkpoint: pass --checkpoint FILE.safetensors "
                         f"or a folder of them (made by `insertbench train {trained_by} ...`)")
    path = Path(checkpoint)
    return load_one(path) if not path.is_dir() else load_per_task(path, load_one)


def load_per_task(folder: Path, load_one) -> PerTaskPolicy:
    """Every ``*.safetensors`` of ``folder`` through ``load_one(file)`` (a policy with the
    ``env_id`` it was trained on) -> one model per task; two files for one task are refused."""
    policies = {}
    for file in sorted(folder.glob("*.safetensors")):
        policy = load_one(file)
        if policy.env_id is None:
            raise ValueError(f"{file} does not say which task it was trained on (training.env_id)")
        if policy.env_id in policies:
            raise ValueError(f"{folder} holds two checkpoints trained on {policy.env_id}")
        policies[policy.env_id] = policy
    if not policies:
        raise FileNotFoundError(f"no .safetensors checkpoints in {folder}")
    return PerTaskPolicy(policies, str(folder))


def make_policy(checkpoint: str | None = None, n_action_steps: int | None = None,
                num_inference_steps: int | None = None, backend: str = "torch",
                execution: str = "stream") -> PoseDiffusionPolicy | PerTaskPolicy:
    """Factory of PoseDP (entry point ``posedp``)."""
    return load_policy(checkpoint, "disentangled", n_action_steps, num_inference_steps, backend, execution)
