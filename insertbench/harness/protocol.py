"""The policy protocol: what the harness gives a policy and what it expects back.

A policy is any object with

- ``observations``: the observation keys it reads (a subset of the env's ``obs_mode``
  keys, docs/env.md); the harness picks the smallest ``obs_mode`` that provides them;
- ``reset(task_info)``: called before every episode with a ``TaskInfo``;
- ``act(obs) -> action``: the env action, a (9,) target pose T_b^e of the tool-centre
  point (position m + R6D).

The simulation waits while ``act`` computes: an episode is a sequence of
``act``/``env.step`` calls, so a slow policy costs wall-clock time, not task time (the
harness bounds it with a per-step timeout instead).

Policies are built by a factory ``factory(checkpoint: str | None = None, **kwargs)``,
found by import path (``package.module:factory``) or by the name of an entry point in the
group ``insertbench.policies``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True)
class TaskInfo:
    """What a policy learns about the episode before it starts."""

    env_id: str
    split: str  # train | id | ood
    control_hz: float
    obs_mode: str
    action_space: Any  # gymnasium.spaces.Box(9,)
    seed: int  # for the policy's own random number generator
    goal: dict[str, np.ndarray] = field(default_factory=dict)  # goal_rgb / goal_depth when observed


@runtime_checkable
class Policy(Protocol):
    observations: tuple[str, ...]

    def reset(self, task_info: TaskInfo) -> None: ...

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray: ...
