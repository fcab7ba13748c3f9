"""``make_env`` and ``make_vector_env``: the entry points of every registered id
(insertbench.registration).

It builds ``InsertionEnv`` from the id's task arguments, refusing the ones that would
define another task under its name (``gymnasium.make("InsertBench/MetalPart-0.28mm-v1",
clearance_mm=0.1)`` would otherwise build a 0.1 mm task called 0.28 mm), and wraps it in a
``TimeLimit`` at the episode's number of control steps, so that
``env.spec.max_episode_steps`` follows ``control_hz``; ``make_vector_env`` builds
``InsertionVectorEnv`` (``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``)
from the same envs under the same time limit. Its own module: registration runs at
``import insertbench`` and must not import the env (mujoco, and a cycle through it).
"""

from __future__ import annotations

import gymnasium as gym
from gymnasium.vector import AutoresetMode

from insertbench.env import InsertionEnv
from insertbench.vector_env import InsertionVectorEnv

TASK_KWARGS = ("task", "clearance_mm", "task_spec")  # define the task (docs/env.md)
ANY_CLEARANCE_ID = "InsertBench/MetalPart-v1"


def make_env(registered_task: dict, refused_kwargs=TASK_KWARGS, **kwargs) -> gym.Env:
    """``InsertionEnv(**registered_task, **kwargs)`` in a ``TimeLimit``; ValueError for a
    kwarg in ``refused_kwargs`` (the id fixes it)."""
    env = _insertion_env(registered_task, refused_kwargs, kwargs)
    return gym.wrappers.TimeLimit(env, env.max_episode_steps)


def make_vector_env(num_envs: int, registered_task: dict, refused_kwargs=TASK_KWARGS, max_episode_steps=None,
                    nthread=None, autoreset_mode=AutoresetMode.NEXT_STEP, **kwargs) -> gym.vector.VectorEnv:
    """``num_envs`` of ``make_env``'s envs in an ``InsertionVectorEnv`` (``nthread`` physics
    threads, by default one per env up to the CPUs there are)."""
    return InsertionVectorEnv(lambda: _insertion_env(registered_task, refused_kwargs, kwargs), num_envs,
                              max_episode_steps=max_episode_steps, nthread=nthread, autoreset_mode=autoreset_mode)


def _insertion_env(registered_task: dict, refused_kwargs, kwargs: dict) -> InsertionEnv:
    refused = [k for k in refused_kwargs if k in kwargs]
    if refused:
        fixed = ", ".join(f"{k}={v!r}" for k, v in registered_task.items())
        raise ValueError(f"{', '.join(refused)}= would define another task under an id that fixes {fixed}; "
                         f"make the task you mean, e.g. gymnasium.make({ANY_CLEARANCE_ID!r}, clearance_mm=0.1)")
    return InsertionEnv(**registered_task, **kwargs)
