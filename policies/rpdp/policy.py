"""RPDP and RPDP w/ Cat as InsertBench policies: PoseDP's policy (its executor, seeding and
batched protocol, insertbench.policies.posedp.policy) with the crops added to the model's
input (``model_input``) and the PRGF gate recorded per predicted chunk.

The goal crop is by default the one stored in the checkpoint (a training demonstration's
seated last frame); ``goal="env"`` uses the env's render of the part seated at the *true*
target instead, an ablation that sees ground truth: the policy is then ``privileged`` (†).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from insertbench.harness.executor import SettleConfig, settle_for
from insertbench.harness.protocol import TaskInfo
from insertbench.policies.posedp.normalizer import PoseNormalizer
from insertbench.policies.posedp.policy import (PerTaskPolicy, PoseDiffusionPolicy, checkpoint_env_id,
                                                load_file_or_folder)
from insertbench.policies.rpdp.checkpoint import load_checkpoint
from insertbench.policies.rpdp.config import GOALS
from insertbench.policies.rpdp.model import RPDPModel
from insertbench.policies.rpdp.rgbd import Frame, encoder_input, frame_of, stack_frames

IMAGE_OBSERVATIONS = ("rgb", "depth", "crop_box", "target_pose", "T_base_camera")
ENV_GOAL_OBSERVATIONS = ("goal_rgb", "goal_depth", "goal_crop_box")


class RPDPPolicy(PoseDiffusionPolicy):
    def __init__(self, model: RPDPModel, normalizer: PoseNormalizer, K_full: np.ndarray, goal: Frame,
                 goal_source: str = "demo", n_action_steps: int | None = None, num_inference_steps: int | None = None,
                 seed: int = 0, env_id: str | None = None, settle: SettleConfig | None = None):
        if goal_source not in GOALS:
            raise ValueError(f"goal must be one of {GOALS}, got {goal_source!r}")
        super().__init__(model, normalizer, n_action_steps, num_inference_steps, seed, env_id, "torch", settle)
        cfg = model.rpdp_config
        self.crop_size = cfg.crop_size  # the harness makes the env render crops of this size
        self.xyz_scale_m = cfg.xyz_scale_m
        self.K_full = np.asarray(K_full, dtype=float)
        self.goal_source = goal_source
        self.privileged = goal_source == "env"
        extra = IMAGE_OBSERVATIONS + (ENV_GOAL_OBSERVATIONS if self.privileged else ())
        self.observations = tuple(dict.fromkeys(self.executor.observations + extra))
        self.stored_goal = encoder_input(*stack_frames([goal]), self.xyz_scale_m)  # (1, 6, S, S)
        if self.stored_goal.shape[-1] != cfg.crop_size:
            raise ValueError(f"the stored goal crop is {self.stored_goal.shape[-1]} px, the model's {cfg.crop_size} px")
        self.gates: list[list[float]] = []  # per slot: the mean PRGF gate of every chunk predicted (empty for Cat)

    def reset_batch(self, task_infos: list[TaskInfo]) -> None:
        super().reset_batch(task_infos)
        self.gates = [[] for _ in task_infos]

    def model_input(self, observations: list[dict]):
        pose = super().model_input(observations)
        current = encoder_input(*stack_frames([frame_of(o, self.K_full) for o in observations]), self.xyz_scale_m)
        if self.goal_source == "env":
            goal = encoder_input(*stack_frames([frame_of(o, self.K_full, "goal_") for o in observations]),
                                 self.xyz_scale_m)
        else:
            goal = self.stored_goal.expand(len(observations), -1, -1, -1)
        return pose, current, goal

    def _predict_slots(self, slots: list[int], observations: list[dict]) -> np.ndarray:
        chunks = super()._predict_slots(slots, observations)
        gate = self.model.mean_gate()
        if gate is not None:
            for slot, g in zip(slots, gate.tolist()):
                self.gates[slot].append(g)
        return chunks


def _load_one(path: Path, fusion: str, goal: str, n_action_steps, num_inference_steps, settle) -> RPDPPolicy:
    model, normalizer, K_full, goal_frame, doc = load_checkpoint(path)
    if model.rpdp_config.fusion != fusion:
        raise ValueError(f"{path} holds a model with the {model.rpdp_config.fusion!r} fusion, not {fusion!r}: "
                         f"load it with the policy it was trained as")
    return RPDPPolicy(model, normalizer, K_full, goal_frame, goal, n_action_steps, num_inference_steps,
                      env_id=checkpoint_env_id(doc), settle=settle)


def load_policy(checkpoint: str | None, fusion: str, goal: str = "demo", n_action_steps: int | None = None,
                num_inference_steps: int | None = None, execution: str = "stream") -> RPDPPolicy | PerTaskPolicy:
    """A checkpoint of ``insertbench train rpdp|rpdp-cat``, or a folder of them (one per task)."""
    settle = settle_for(execution)
    return load_file_or_folder(
        checkpoint, lambda file: _load_one(file, fusion, goal, n_action_steps, num_inference_steps, settle),
        "RPDP", "rpdp|rpdp-cat")


def make_policy(checkpoint: str | None = None, goal: str = "demo", n_action_steps: int | None = None,
                num_inference_steps: int | None = None, execution: str = "stream") -> RPDPPolicy | PerTaskPolicy:
    """Factory of RPDP (entry point ``rpdp``); ``goal="env"``: the privileged goal ablation (†)."""
    return load_policy(checkpoint, "prgf", goal, n_action_steps, num_inference_steps, execution)


def make_cat_policy(checkpoint: str | None = None, goal: str = "demo", n_action_steps: int | None = None,
                    num_inference_steps: int | None = None, execution: str = "stream") -> RPDPPolicy | PerTaskPolicy:
    """Factory of RPDP w/ Cat (entry point ``rpdp-cat``)."""
    return load_policy(checkpoint, "cat", goal, n_action_steps, num_inference_steps, execution)
