"""Training pairs from demonstrations: (observed T_t^s at t, labels[t] = the observed
T_t^s at t+1 ... t+h), one pair per demonstrated step.

A demo is anything shaped like ``insertbench.demos.Demo``: ``observations["rel_pose"]``
(T+1, 9) and ``labels`` (T, h, 9).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def training_pairs(demos: Sequence, horizon: int) -> tuple[np.ndarray, np.ndarray]:
    """-> obs (N, 9), chunks (N, horizon, 9), N = total steps over the demos."""
    if len(demos) == 0:
        raise ValueError("no demonstrations to train on")
    obs, chunks = [], []
    for i, demo in enumerate(demos):
        rel = np.asarray(demo.observations["rel_pose"], dtype=float)
        labels = np.asarray(demo.labels, dtype=float)
        T = labels.shape[0]
        if labels.ndim != 3 or labels.shape[1:] != (horizon, 9):
            raise ValueError(f"demo {i}: labels must be (T, {horizon}, 9) for horizon {horizon}, "
                             f"got {labels.shape}")
        if rel.shape != (T + 1, 9):
            raise ValueError(f"demo {i}: rel_pose must be (T + 1, 9) = ({T + 1}, 9), got {rel.shape}")
        obs.append(rel[:T])
        chunks.append(labels)
    obs, chunks = np.concatenate(obs), np.concatenate(chunks)
    if not (np.isfinite(obs).all() and np.isfinite(chunks).all()):
        raise ValueError("demonstrations contain NaN or inf poses")
    return obs, chunks
