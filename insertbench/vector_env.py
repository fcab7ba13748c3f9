"""InsertionVectorEnv: N InsertionEnvs stepped together, their physics on parallel threads.

``gymnasium.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` builds it
(docs/env.md). One control step runs each env's Python in turn and their physics (each its
own ``mujoco.rollout`` call, which holds no GIL) on a thread pool at once
(insertbench.physics_threads), so one env's physics overlaps the others' Python and the
other envs' physics.

The envs are the single env's class running its own code, so the same seeds give
``SyncVectorEnv``'s episodes bit for bit. Not one threaded rollout call for all envs:
``mujoco.rollout``'s MjData are one per worker thread (a worker takes whichever rollout is
next), so after such a call no env's MjData would hold what its own last substep left
(contacts, sensor values, the solver's warm start), which the env reads next.

Autoreset follows Gymnasium's modes (``autoreset_mode``; ``NEXT_STEP`` by default, as for
``SyncVectorEnv``), and the time limit is the ``TimeLimit`` rule of ``gymnasium.make``'s env:
an episode is truncated at its ``max_episode_steps``-th step, terminated or not.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space, concatenate, create_empty_array

from insertbench.env import InsertionEnv
from insertbench.physics_threads import PhysicsThreads, available_cpus, check_count


class InsertionVectorEnv(VectorEnv):
    """``num_envs`` envs from ``make_env`` (each an unwrapped ``InsertionEnv``) stepped in lock-step."""

    def __init__(self, make_env: Callable[[], InsertionEnv], num_envs: int, max_episode_steps: int | None = None,
                 nthread: int | None = None, autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP):
        for name, value in (("num_envs", num_envs), ("nthread", nthread), ("max_episode_steps", max_episode_steps)):
            if value is not None:
                check_count(name, value)
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.envs = [make_env() for _ in range(num_envs)]
        if not all(isinstance(env, InsertionEnv) for env in self.envs):
            raise TypeError("make_env must return an unwrapped InsertionEnv")
        self.num_envs = num_envs
        first = self.envs[0]
        self.metadata = dict(first.metadata, autoreset_mode=self.autoreset_mode)
        self.render_mode = first.render_mode
        self.single_observation_space, self.single_action_space = first.observation_space, first.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        # The TimeLimit every id's single env carries (registered_env.make_env), and a shorter one if asked.
        self.max_episode_steps = min(first.max_episode_steps, max_episode_steps or first.max_episode_steps)
        self.nthread = min(num_envs, available_cpus()) if nthread is None else nthread
        self._physics: PhysicsThreads | None = PhysicsThreads(self.nthread)
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._ended = np.zeros(num_envs, dtype=np.bool_)  # the last step ended the episode
        self._obs: list[dict | None] = [None] * num_envs  # each env's latest observation

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """Reset every env (or those of ``options["reset_mask"]``); ``seed`` as ``SyncVectorEnv``'s:
        None, an int (env i gets seed + i) or one seed per env."""
        if seed is None:
            seed = [None] * self.num_envs
        elif isinstance(seed, numbers.Integral) and not isinstance(seed, bool):
            seed = [int(seed) + i for i in range(self.num_envs)]
        if len(seed) != self.num_envs:
            raise ValueError(f"seed must be one per env ({self.num_envs}), got {len(seed)}")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(self.num_envs, dtype=np.bool_)
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (self.num_envs,)
                  and mask.any()):
            raise ValueError(f"options['reset_mask'] must be a bool array of shape ({self.num_envs},) "
                             f"with a True, got {mask!r}")
        infos = {}
        for i in np.flatnonzero(mask):
            self._obs[i], info = self._reset_env(i, seed[i], options)
            infos = self._add_info(infos, info, i)
        return self._batch(), infos

    def step(self, actions):
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != (self.num_envs, 9):
            raise ValueError(f"actions must have shape ({self.num_envs}, 9), got {actions.shape}")
        bad_rows = np.flatnonzero(~np.isfinite(actions).all(axis=1))
        if bad_rows.size:  # refused before any env moves: no env is left half-stepped
            raise ValueError(f"actions contain NaN or inf in rows {bad_rows.tolist()}")
        if self.autoreset_mode == AutoresetMode.DISABLED and self._ended.any():
            raise RuntimeError(f"envs {np.flatnonzero(self._ended).tolist()} ended with autoreset disabled: "
                               "reset them first (reset(options={'reset_mask': ...}))")
        resetting = self._ended.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP else np.zeros_like(self._ended)
        stepping = np.flatnonzero(~resetting).tolist()
        stepped = dict(zip(stepping, self._physics.step([self.envs[i] for i in stepping], actions[stepping])))
        obs, infos = self._obs, {}
        rewards = np.zeros(self.num_envs, dtype=np.float64)
        terminations, truncations = np.zeros_like(self._ended), np.zeros_like(self._ended)
        for i in range(self.num_envs):
            if resetting[i]:
                obs[i], info = self._reset_env(i, None, None)
            else:
                obs[i], rewards[i], terminations[i], truncations[i], info = stepped[i]
                self._elapsed[i] += 1
                truncations[i] |= self._elapsed[i] >= self.max_episode_steps  # gymnasium's TimeLimit
                if self.autoreset_mode == AutoresetMode.SAME_STEP and (terminations[i] or truncations[i]):
                    infos = self._add_info(infos, {"final_obs": obs[i], "final_info": info}, i)
                    obs[i], info = self._reset_env(i, None, None)
            infos = self._add_info(infos, info, i)
        self._ended = (terminations | truncations) if self.autoreset_mode != AutoresetMode.SAME_STEP \
            else np.zeros_like(self._ended)
        return self._batch(), rewards, terminations, truncations, infos

    def render(self):
        return tuple(env.render() for env in self.envs)

    def close_extras(self, **kwargs):
        if self._physics is not None:
            self._physics.close()
            self._physics = None
        for env in self.envs:
            env.close()

    # -------------------------------------------------------------- internals
    def _reset_env(self, i: int, seed: int | None, options: dict | None):
        self._elapsed[i], self._ended[i] = 0, False
        return self.envs[i].reset(seed=seed, options=options)

    def _batch(self) -> dict:
        """The envs' latest observations, batched into new arrays."""
        out = create_empty_array(self.single_observation_space, n=self.num_envs, fn=np.zeros)
        return concatenate(self.single_observation_space, self._obs, out)
