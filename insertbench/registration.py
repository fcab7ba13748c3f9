"""Gymnasium registration of every InsertBench id (the id table lives in tasks.py).

Every id makes its env through ``insertbench.registered_env:make_env`` and its native vector
env (``gymnasium.make_vec(id, n, vectorization_mode="vector_entry_point")``) through
``make_vector_env``: a fixed id refuses the kwargs that define a task (``task``,
``clearance_mm``, ``task_spec``), ``MetalPart-v1`` takes any ``clearance_mm`` and refuses
the other two (docs/env.md).
"""

from __future__ import annotations

import gymnasium as gym

from insertbench.perception.noise import BENCHMARK_PROFILE
from insertbench.tasks import registered_ids

ENTRY_POINT = "insertbench.registered_env:make_env"  # by name: registering imports no env
VECTOR_ENTRY_POINT = "insertbench.registered_env:make_vector_env"  # make_vec(..., "vector_entry_point")


def register_envs() -> None:
    # The benchmark setting: poses as a FoundationPose-like estimator reports them.
    for env_id, task in registered_ids().items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT,
                         kwargs={"registered_task": task, "pose_noise": BENCHMARK_PROFILE})
    if "InsertBench/MetalPart-v1" not in gym.registry:
        # Any clearance: gymnasium.make("InsertBench/MetalPart-v1", clearance_mm=0.05)
        gym.register(id="InsertBench/MetalPart-v1", entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT,
                     kwargs={"registered_task": {"task": "MetalPart"}, "refused_kwargs": ("task", "task_spec"),
                             "pose_noise": BENCHMARK_PROFILE})
