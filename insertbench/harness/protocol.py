"""The policy protocol: what the harness gives a policy and what it expects back.

A policy is any object with

- ``observations``: the observation keys it reads (docs/env.md); the harness picks the
  smallest ``obs_mode`` that provides them (``obs_mode_for``) and passes only these keys;
- ``crop_size`` (optional, default None): the side in pixels of the RGBD crops it reads (an
  image policy's input size); the harness makes the env with it and records it in the
  results file; None: the env's default (96);
- ``privileged`` (optional, default False): True for a policy that acts on the simulator's
  ground truth; the harness then adds the env's ``info`` dict to every observation under
  ``PRIVILEGED_INFO_KEY`` ("info"), and results and the leaderboard mark it privileged;
- ``training`` (optional, default None): how a learned policy was trained, as JSON data
  with the training seed under ``"seed"`` (an int) and whatever else sets the trained
  method (data, steps, model size, ...). Results record it (``policy.training``); the
  leaderboard pools the files of one method that differ only in ``training["seed"]``;
- ``reset(task_info)``: called before every episode with a ``TaskInfo``; it must reset all
  episode state, and any randomness must come from ``task_info.seed`` (an episode then
  gives the same result whichever worker runs it, and a resumed run equals an
  uninterrupted one);
- ``act(obs) -> action``: the env action, a (9,) target pose T_b^e of the tool-centre
  point (position m + R6D);
- ``finished()`` (optional): True when the policy has nothing more to try (a blind push
  that has come to rest, say). The harness then ends the episode after that step, as a
  failure classified from the state it ended in (``jam``, ``miss``, ``timeout``, ...);
  an episode the policy ends early can never count as a success it would have had later,
  so the option only saves the time of waiting for the time limit.

A policy may also take several episodes at once (the optional **batched protocol**; the
harness uses it with ``--batch-size B`` > 1 and the plain one otherwise):

- ``reset_batch(task_infos)``: starts ``len(task_infos)`` episodes in lock-step, slot ``i``
  being the episode of ``task_infos[i]``; it replaces all episode state, and each slot's
  randomness must come from its own ``task_infos[i].seed`` only, so that an episode's
  result does not depend on which others share its batch;
- ``act_batch(observations) -> (B, 9)``: one action per slot. ``observations[i]`` is slot
  ``i``'s observation, or ``None`` once its episode has ended (the row returned for it is
  ignored). The harness gives every batch's episodes one task;
- ``finished_batch()`` (optional): B booleans, ``finished()`` per slot.

A batched policy implements ``reset`` and ``act`` as well: the harness falls back to them
when a batched call fails (``BATCHED_METHODS``, ``is_batched``).

The simulation waits while ``reset`` and ``act`` compute: an episode is a sequence of
``act``/``env.step`` calls, so a slow policy costs wall-clock time, not task time (the
harness bounds each call with a per-step timeout instead).

Policies are built by a factory ``factory(checkpoint: str | None = None, **kwargs)``,
found by import path (``package.module:factory``) or by the name of an entry point in the
group ``insertbench.policies`` (insertbench.harness.loading).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

PRIVILEGED_INFO_KEY = "info"

# The observation keys each obs_mode adds (insertbench.env.OBS_MODES; checked by the tests).
POSE_KEYS = ("rel_pose", "source_pose", "target_pose", "ee_pose", "joint_pos", "T_base_camera", "wrist_ft")
RGBD_KEYS = ("rgb", "depth", "crop_box", "goal_rgb", "goal_depth", "goal_crop_box")
POINTCLOUD_KEYS = ("pointcloud",)
CAMERA_RGB_KEYS = ("front_rgb", "wrist_rgb")
CAMERA_DEPTH_KEYS = ("front_depth", "wrist_depth")
GOAL_KEYS = ("goal_rgb", "goal_depth", "goal_crop_box")
# The keys each mode adds to the pose ones, smallest first (obs_mode_for picks the first that fits).
MODE_KEYS = {"pose": (), "pose+rgbd": RGBD_KEYS, "pose+pointcloud": POINTCLOUD_KEYS, "images": CAMERA_RGB_KEYS,
             "images+depth": CAMERA_RGB_KEYS + CAMERA_DEPTH_KEYS,
             "all": RGBD_KEYS + POINTCLOUD_KEYS + CAMERA_RGB_KEYS + CAMERA_DEPTH_KEYS}


@dataclass(frozen=True)
class TaskInfo:
    """What a policy learns about the episode before it starts."""

    env_id: str
    split: str  # train | id | ood
    control_hz: float
    obs_mode: str
    action_space: Any  # gymnasium.spaces.Box(9,)
    seed: int  # for the policy's own random number generator (never the env's seed)
    goal: dict[str, np.ndarray] = field(default_factory=dict)  # goal_rgb / goal_depth / goal_crop_box when observed


@runtime_checkable
class Policy(Protocol):
    observations: tuple[str, ...]

    def reset(self, task_info: TaskInfo) -> None: ...

    def act(self, obs: dict[str, np.ndarray]) -> np.ndarray: ...


BATCHED_METHODS = ("reset_batch", "act_batch")


def is_batched(policy) -> bool:
    """Whether the policy implements the batched protocol (``reset_batch`` and ``act_batch``)."""
    return all(callable(getattr(policy, name, None)) for name in BATCHED_METHODS)


def obs_mode_for(observations) -> str:
    """The smallest env ``obs_mode`` that provides every key in ``observations``: the first
    of ``MODE_KEYS`` (smallest first) whose image keys include the ones asked for; ``pose``
    for pose keys only, ``all`` where they come from two of the other modes."""
    keys = set(observations)
    known = POSE_KEYS + RGBD_KEYS + POINTCLOUD_KEYS + CAMERA_RGB_KEYS + CAMERA_DEPTH_KEYS
    unknown = keys - set(known)
    if unknown:
        raise ValueError(f"unknown observation keys {sorted(unknown)}; known: {', '.join(known)}")
    return next(mode for mode, mode_keys in MODE_KEYS.items() if keys - set(POSE_KEYS) <= set(mode_keys))


def is_privileged(policy) -> bool:
    return bool(getattr(policy, "privileged", False))


def training_of(policy) -> dict | None:
    """The policy's optional ``training`` record (module doc), checked: None, or JSON data
    with an int ``"seed"``."""
    training = getattr(policy, "training", None)
    if training is None:
        return None
    name = type(policy).__name__
    if not isinstance(training, dict) or isinstance(training.get("seed"), bool) or \
            not isinstance(training.get("seed"), int):
        raise TypeError(f"{name}.training must be None or a dict with the training seed (an int) under 'seed', "
                        f"got {training!r}")
    try:
        return json.loads(json.dumps(training, allow_nan=False))
    except (TypeError, ValueError):
        raise TypeError(f"{name}.training must be JSON data (results record it), got {training!r}") from None


def crop_size_of(policy) -> int | None:
    """The policy's declared ``crop_size`` (None: it declares none), checked."""
    size = getattr(policy, "crop_size", None)
    if size is not None and (isinstance(size, bool) or not isinstance(size, int) or size < 8):
        raise TypeError(f"{type(policy).__name__}.crop_size must be a whole number of pixels >= 8 or None, "
                        f"got {size!r}")
    return size


def env_kwargs_for(policy) -> dict:
    """The env kwargs the harness runs ``policy`` with: the smallest ``obs_mode`` that gives
    its observations and the crop it declares (none: the env's default)."""
    kwargs = {"obs_mode": obs_mode_for(check_policy(policy))}
    crop = crop_size_of(policy)
    return kwargs if crop is None else kwargs | {"crop_size": crop}


def make_env(env_id: str, policy, **env_kwargs):
    """The env of ``env_id`` as the harness makes it for ``policy`` (``env_kwargs_for``,
    no env checker), with ``env_kwargs`` added (a map's ``pose_noise_scale``, say): what a
    script that replays or varies an evaluation's episodes must use, so that its episodes
    are the evaluation's."""
    import gymnasium as gym

    import insertbench  # noqa: F401  (registers the ids)

    clash = set(env_kwargs) & {"obs_mode", "crop_size"}
    if clash:
        raise ValueError(f"{', '.join(sorted(clash))} come from the policy's declaration, not from env_kwargs")
    return gym.make(env_id, **env_kwargs_for(policy), **env_kwargs, disable_env_checker=True)


def has_finished(policy) -> bool:
    """The policy's optional ``finished()`` (False for a policy without one)."""
    finished = getattr(policy, "finished", None)
    return bool(finished()) if callable(finished) else False


def check_policy(policy) -> tuple[str, ...]:
    """The policy's declared observations, after checking it follows the protocol
    (TypeError / ValueError with what is missing)."""
    missing = [name for name in ("reset", "act") if not callable(getattr(policy, name, None))]
    if missing:
        raise TypeError(f"{type(policy).__name__} is not a policy: it lacks {', '.join(missing)}()")
    batched = [name for name in BATCHED_METHODS if callable(getattr(policy, name, None))]
    if batched and len(batched) < len(BATCHED_METHODS):
        raise TypeError(f"{type(policy).__name__} has {batched[0]}() but not "
                        f"{(set(BATCHED_METHODS) - set(batched)).pop()}(): the batched protocol needs both")
    obs = getattr(policy, "observations", None)
    if obs is None or isinstance(obs, str) or not all(isinstance(k, str) for k in obs):
        raise TypeError(f"{type(policy).__name__}.observations must be a tuple of observation keys, got {obs!r}")
    privileged = getattr(policy, "privileged", False)
    if not isinstance(privileged, bool):
        raise TypeError(f"{type(policy).__name__}.privileged must be True or False, got {privileged!r}")
    obs = tuple(obs)
    obs_mode_for(obs)  # known keys
    training_of(policy)
    return obs
