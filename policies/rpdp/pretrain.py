"""Pretraining of the goal-conditioned RGBD encoder in simulation, in place of FoundationPose's
RefineNet weights (which the paper starts from and which cannot be downloaded here): the one
deliberate deviation from the paper (docs/policies.md, "RPDP").

As RefineNet itself is trained: a (current, goal) crop pair of one scene, the goal with the
part seated (the env's goal render) and the current crop with the part at a random
perturbation of the seated pose, lifted clear of the target so that it is placed without
contact (random target placements: the ``id`` split; lighting fixed); the encoder, followed
by a small head, regresses the true relative pose delta T_seated^-1 T_current (in the
target frame; translation in units of ``TRANSLATION_UNIT_M`` + R6D), computed from the
env's ``info`` after the placement. Colour, depth and pose noise are the env's defaults.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from safetensors.torch import load_file
from torch import nn
from tqdm import tqdm

from insertbench import se3
from insertbench.policies.posedp.checkpoint import read_document, write_checkpoint
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.image_encoder import GoalConditionedRGBDEncoder
from insertbench.policies.rpdp.rgbd import Frame, encoder_input, frame_of, stack_frames

FORMAT = "insertbench.rgbd_encoder/1"
TRANSLATION_UNIT_M = 0.01  # the regressed translation, in cm (values of order 1)
# The perturbation of the seated pose (target frame): sideways and about the axis small
# enough to stay in the crop's view of the port, lifted 1-20 mm above the entry.
LATERAL_MM, LIFT_MM, TILT_DEG, YAW_DEG = 4.0, (1.0, 20.0), 4.0, 8.0
ENCODER_FIELDS = ("crop_size", "stem_dims", "embed_dim", "patch_size", "token_dim", "n_heads", "xyz_scale_m")


@dataclass(frozen=True)
class PretrainConfig:
    steps: int = 2000
    n_pairs: int = 256  # pairs rendered per task, then sampled with replacement
    batch_size: int = 32
    lr: float = 3e-4
    seed: int = 0

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def random_delta(rng: np.random.Generator, insertion_depth_mm: float) -> np.ndarray:
    """T_seated^-1 T_current: the part lifted above the entry, shifted, tilted and turned."""
    lift = rng.uniform(*LIFT_MM) + insertion_depth_mm
    t = np.r_[rng.uniform(-LATERAL_MM, LATERAL_MM, 2), lift] * 1e-3
    tilt_axis = rng.uniform(0, 2 * np.pi)
    axis_angle = np.r_[np.cos(tilt_axis), np.sin(tilt_axis), 0.0] * np.deg2rad(rng.uniform(0, TILT_DEG))
    R = se3.exp_so3(axis_angle) @ se3.rot_z(np.deg2rad(rng.uniform(-YAW_DEG, YAW_DEG)))
    return se3.make_pose(R, t)


def delta_target(info: dict, T_target_seated: np.ndarray) -> np.ndarray:
    """The regression target from the env's true poses: T_seated^-1 T_t^s (9: translation in
    ``TRANSLATION_UNIT_M`` + R6D)."""
    T_t_s = se3.inverse(info["T_base_target"]) @ info["T_base_source"]
    delta = se3.pose_to_pose9(se3.inverse(T_target_seated) @ T_t_s)
    delta[:3] /= TRANSLATION_UNIT_M
    return delta


def render_pair(env, seed: int, rng: np.random.Generator, K_full: np.ndarray) -> tuple[Frame, Frame, np.ndarray]:
    """One (current, goal, delta) of the scene ``env.reset(seed=seed)``."""
    base = env.unwrapped
    obs, info = env.reset(seed=seed)
    goal = frame_of(obs, K_full, prefix="goal_")
    T_b_t, T_b_s = info["T_base_target"], info["T_base_source"]
    T_e_s = se3.inverse(info["T_base_ee"]) @ T_b_s
    T_t_seated = se3.make_pose(np.eye(3), (0.0, 0.0, -base.task_spec.insertion_depth_mm * 1e-3))
    base.place(T_b_t, T_t_seated @ random_delta(rng, base.task_spec.insertion_depth_mm), T_e_s)
    obs, info = base.observe()
    return frame_of(obs, K_full), goal, delta_target(info, T_t_seated)


def render_pairs(env_ids: list[str], n_pairs: int, crop_size: int, seed: int, progress: bool = True):
    """-> (current, goal) stack_frames tensors and the (N, 9) targets of n_pairs per task."""
    import gymnasium as gym

    current, goal, targets = [], [], []
    for j, env_id in enumerate(env_ids):
        env = gym.make(env_id, split="id", obs_mode="pose+rgbd", crop_size=crop_size, disable_env_checker=True)
        K_full = env.unwrapped.camera_intrinsics()
        rng = np.random.default_rng([seed, j])
        for k in tqdm(range(n_pairs), desc=f"render {env_id.removeprefix('InsertBench/')}", disable=not progress):
            c, g, d = render_pair(env, seed * 1_000_003 + 10_000 * j + k, rng, K_full)
            current.append(c), goal.append(g), targets.append(d)
        env.close()
    return stack_frames(current), stack_frames(goal), torch.as_tensor(np.stack(targets), dtype=torch.float32)


class PretrainModel(nn.Module):
    """The encoder and a small head: f_img -> Linear, LayerNorm, ReLU -> Linear -> 9."""

    def __init__(self, config: RPDPConfig):
        super().__init__()
        self.encoder = GoalConditionedRGBDEncoder(config)
        self.head = nn.Sequential(nn.Linear(config.image_dim, 256), nn.LayerNorm(256), nn.ReLU(), nn.Linear(256, 9))

    def forward(self, current: torch.Tensor, goal: torch.Tensor) -> torch.Tensor:
        return self.head(self.encoder(current, goal))


def pretrain(env_ids: list[str], config: RPDPConfig, pc: PretrainConfig, progress: bool = True
             ) -> tuple[GoalConditionedRGBDEncoder, dict]:
    """-> (the trained encoder, the record: losses, seconds)."""
    t0 = time.perf_counter()
    current, goal, targets = render_pairs(env_ids, pc.n_pairs, config.crop_size, pc.seed, progress)
    render_s = time.perf_counter() - t0
    torch.manual_seed(pc.seed)
    generator = torch.Generator().manual_seed(pc.seed)
    model = PretrainModel(config).train()
    optimizer = torch.optim.AdamW(model.parameters(), lr=pc.lr, weight_decay=1e-6)
    n, losses = targets.shape[0], np.empty(pc.steps)
    t1 = time.perf_counter()
    bar = tqdm(range(pc.steps), desc="pretrain rgbd-encoder", unit="step", disable=not progress)
    for step in bar:
        idx = torch.randint(0, n, (pc.batch_size,), generator=generator)
        pred = model(encoder_input(*(t[idx] for t in current), config.xyz_scale_m),
                     encoder_input(*(t[idx] for t in goal), config.xyz_scale_m))
        loss = nn.functional.mse_loss(pred, targets[idx])
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        losses[step] = loss.item()
        bar.set_postfix(loss=f"{losses[max(0, step - 19):step + 1].mean():.4f}", refresh=False)
    # The loss of predicting the mean delta: what the encoder has to beat.
    baseline = float(((targets - targets.mean(0)) ** 2).mean())
    record = {**pc.to_dict(), "tasks": list(env_ids), "n_samples": n, "render_seconds": round(render_s, 1),
              "seconds": round(time.perf_counter() - t1, 1), "first_loss": float(losses[:min(20, pc.steps)].mean()),
              "final_loss": float(losses[-min(100, pc.steps):].mean()), "mean_predictor_loss": baseline}
    return model.encoder.eval(), record


def encoder_fields(config: RPDPConfig) -> dict:
    return {k: v for k, v in config.to_dict().items() if k in ENCODER_FIELDS}


def save_encoder(path: str | Path, encoder: GoalConditionedRGBDEncoder, config: RPDPConfig, record: dict) -> Path:
    doc = {"format": FORMAT, "encoder": encoder_fields(config), "pretraining": record}
    return write_checkpoint(path, encoder.state_dict(), doc)


def load_encoder(encoder: GoalConditionedRGBDEncoder, path: str | Path, config: RPDPConfig) -> dict:
    """Load pretrained weights into ``encoder``, refusing a file made for another encoder."""
    doc = read_document(path, FORMAT)
    want = json.loads(json.dumps(encoder_fields(config)))  # tuples as lists, as stored
    if doc["encoder"] != want:
        raise ValueError(f"{path} holds an encoder of {doc['encoder']}, this policy's is {want}: pretrain one "
                         f"at this size (insertbench pretrain rgbd-encoder --size ...)")
    encoder.load_state_dict(load_file(str(path)), strict=True)
    return doc
