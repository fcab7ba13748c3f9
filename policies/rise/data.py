"""Training pairs from demonstrations: (the point cloud observed at t, the chunk of the
h env actions from t on: absolute end-effector targets T_b^e, translation m + R6D),
one pair per demonstrated step. Past a demo's last action the chunk repeats it (hold
the pose: a recording ends with the part seated), as Diffusion Policy pads its chunks.

A demo is anything shaped like ``insertbench.demos.Demo`` recorded with the pointcloud:
``observations["pointcloud"]`` (T+1, N, 3) and ``actions`` (T, 9).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def action_chunks(actions: np.ndarray, horizon: int) -> np.ndarray:
    """(T, 9) actions -> (T, horizon, 9): row t holds actions t .. t + horizon - 1, the last repeated."""
    T = len(actions)
    idx = np.minimum(np.arange(T)[:, None] + np.arange(horizon)[None], T - 1)
    return actions[idx]


def training_pairs(demos: Sequence, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """-> clouds (N, n_points, 3) float32, chunks (N, horizon, 9), N = total steps over the demos."""
    if len(demos) == 0:
        raise ValueError("no demonstrations to train on")
    clouds, chunks = [], []
    for i, demo in enumerate(demos):
        if "pointcloud" not in demo.observations:
            raise ValueError(f"demo {i} has no pointcloud observation: record the demos with "
                             "`insertbench demos --obs pose+pointcloud`")
        cloud = np.asarray(demo.observations["pointcloud"], dtype=np.float32)
        actions = np.asarray(demo.actions, dtype=float)
        T = len(actions)
        if actions.ndim != 2 or actions.shape[1] != 9 or T < 1:
            raise ValueError(f"demo {i}: actions must be (T, 9) with T >= 1, got {actions.shape}")
        if cloud.ndim != 3 or cloud.shape[0] != T + 1 or cloud.shape[2] != 3:
            raise ValueError(f"demo {i}: pointcloud must be (T + 1, N, 3) with T + 1 = {T + 1}, got {cloud.shape}")
        clouds.append(cloud[:T])
        chunks.append(action_chunks(actions, horizon))
    clouds, chunks = np.concatenate(clouds), np.concatenate(chunks)
    if not (np.isfinite(clouds).all() and np.isfinite(chunks).all()):
        raise ValueError("demonstrations contain NaN or inf points or actions")
    return clouds, chunks
