"""Training samples from demonstrations, and the mean / std normalisation ACT applies to
proprioception and actions.

A sample is one demonstrated step t of one episode: the frames of each camera and the
reported ``ee_pose`` at t, and the chunk of the next ``chunk_size`` actions
``actions[t : t + k]`` (absolute end-effector targets, the env's action); steps past the
episode's end are padding (``is_pad``), left out of the loss, as ACT pads.

A demo is anything shaped like ``insertbench.demos.Demo``: ``observations[<camera>_rgb]``
(T+1, H, W, 3) uint8, ``observations["ee_pose"]`` (T+1, 9), ``actions`` (T, 9).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from insertbench.policies.act.config import POSE_DIM, PROPRIO_KEY, ACTConfig

MIN_STD = 1e-3  # a near-constant dimension (an R6D entry of a gripper pointing down) is not blown up


@dataclass(frozen=True)
class MeanStd:
    """Per-dimension (x - mean) / std."""

    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def fit(cls, x: np.ndarray) -> "MeanStd":
        x = np.asarray(x, dtype=float)
        return cls(x.mean(axis=0), np.maximum(x.std(axis=0), MIN_STD))

    def normalize(self, x: np.ndarray) -> np.ndarray:
        return (np.asarray(x, dtype=float) - self.mean) / self.std

    def unnormalize(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x, dtype=float) * self.std + self.mean

    def to_dict(self) -> dict:
        return {"mean": self.mean.tolist(), "std": self.std.tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> "MeanStd":
        return cls(np.asarray(d["mean"], dtype=float), np.asarray(d["std"], dtype=float))


@dataclass
class ACTSamples:
    """Every step of the demos, the frames kept as uint8 (a batch is made float when drawn)."""

    frames: np.ndarray  # (N, n_cameras, H, W, 3) uint8
    proprio: np.ndarray  # (N, 9) reported ee_pose
    actions: np.ndarray  # (N, 9), all episodes end to end
    episode_end: np.ndarray  # (N,) index one past the last action of each step's episode

    def __len__(self) -> int:
        return len(self.proprio)

    def chunks(self, idx: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """-> (actions (B, k, 9), is_pad (B, k)) of the steps ``idx``: padded with the
        episode's last action (masked out of the loss)."""
        steps = idx[:, None] + np.arange(k)[None, :]
        is_pad = steps >= self.episode_end[idx, None]
        steps = np.minimum(steps, self.episode_end[idx, None] - 1)
        return self.actions[steps], is_pad


def act_samples(demos: Sequence, config: ACTConfig) -> ACTSamples:
    if len(demos) == 0:
        raise ValueError("no demonstrations to train on")
    keys = [f"{c}_rgb" for c in config.cameras]
    frames, proprio, actions, ends = [], [], [], []
    n = 0
    for i, demo in enumerate(demos):
        missing = [k for k in (*keys, PROPRIO_KEY) if k not in demo.observations]
        if missing:
            raise ValueError(f"demo {i} lacks the observations {missing}: record the demos with "
                             f"`insertbench demos --obs images`")
        a = np.asarray(demo.actions, dtype=float)
        T = len(a)
        if a.shape != (T, POSE_DIM) or T == 0:
            raise ValueError(f"demo {i}: actions must be (T >= 1, 9), got {a.shape}")
        cams = [np.asarray(demo.observations[k]) for k in keys]
        for k, c in zip(keys, cams):
            if c.dtype != np.uint8 or c.shape != (T + 1, *config.image_hw, 3):
                raise ValueError(f"demo {i}: {k} must be (T + 1, {config.image_hw[0]}, {config.image_hw[1]}, 3) "
                                 f"uint8 for this config, got {c.shape} {c.dtype}")
        frames.append(np.stack([c[:T] for c in cams], axis=1))
        proprio.append(np.asarray(demo.observations[PROPRIO_KEY], dtype=float)[:T])
        actions.append(a)
        n += T
        ends.append(np.full(T, n))
    out = ACTSamples(np.concatenate(frames), np.concatenate(proprio), np.concatenate(actions), np.concatenate(ends))
    if not (np.isfinite(out.proprio).all() and np.isfinite(out.actions).all()):
        raise ValueError("demonstrations contain NaN or inf poses")
    return out
