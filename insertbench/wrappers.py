"""Wrappers that make an InsertBench env usable by standard RL code (Stable-Baselines3).

``DeltaPoseAction``: a normalised ``Box(-1, 1, (6,))`` of bounded end-effector increments in
the target frame, instead of the env's absolute pose (an absolute pose anywhere in the
workspace, as a random or untrained policy gives, throws the part away within a few steps).

``flatten_pose_observation``: the pose keys and ``wrist_ft`` of the ``Dict`` observation as one
float32 vector (``flat_observation``, which a policy run by the harness applies to its ``Dict``
observation the same way), the form SB3's MLP policies take.

``make_rl_env(id)``: the env of an id with the dense reward (insertbench.reward) and both
wrappers; ``gymnasium.make_vec(id, ..., vectorization_mode="sync", wrappers=RL_WRAPPERS)`` (or
``"async"``) gives the same in a vector env (the native vector env takes no wrappers).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.wrappers import TransformObservation

from insertbench import se3

MAX_TRANSLATION_MM = 2.0  # per control step: 60 mm/s at 30 Hz, the scripted expert's approach speed
MAX_ROTATION_DEG = 1.0  # per control step: 30 deg/s at 30 Hz, the scripted expert's turn speed

# The observation keys an RL policy gets (flattened): every pose the env reports, and the
# wrist wrench. Not the joint angles (the poses carry the same), nor images.
RL_OBSERVATION_KEYS = ("rel_pose", "source_pose", "target_pose", "ee_pose", "T_base_camera", "wrist_ft")
_OBSERVED_FRAMES = ("target_pose", "T_base_camera", "ee_pose")  # what DeltaPoseAction reads


class DeltaPoseCommand:
    """The commanded pose and how an increment moves it: the state of ``DeltaPoseAction``,
    also used by a policy that acts through the harness (insertbench.baselines.rl.policy).
    ``low``, ``high``: the workspace box of the position (the absolute action's bounds)."""

    def __init__(self, low, high, max_translation_mm: float = MAX_TRANSLATION_MM,
                 max_rotation_deg: float = MAX_ROTATION_DEG):
        if not (max_translation_mm > 0 and max_rotation_deg > 0):
            raise ValueError("max_translation_mm and max_rotation_deg must be positive")
        self.low, self.high = np.asarray(low, dtype=np.float64), np.asarray(high, dtype=np.float64)
        self.max_translation_m = max_translation_mm * 1e-3
        self.max_rotation_rad = np.deg2rad(max_rotation_deg)
        self.pose: np.ndarray | None = None  # T_b^e last commanded

    def reset(self, obs: dict) -> None:
        """Start from the reported ``ee_pose`` of the first observation."""
        self.pose = se3.pose9_to_pose(obs["ee_pose"])

    def apply(self, action, obs: dict) -> np.ndarray:
        """Move the command by ``action`` in the target frame of ``obs``; the new command (pose9)."""
        if self.pose is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (6,) or not np.all(np.isfinite(a)):
            raise ValueError(f"action must be 6 finite values (translation, rotation), got {action!r}")
        R_b_t = observed_target_rotation(obs)
        dp = R_b_t @ (self.max_translation_m * _clip_unit_norm(a[:3]))
        dw = R_b_t @ (self.max_rotation_rad * _clip_unit_norm(a[3:]))
        T = self.pose
        # A product of rotations stays orthonormal to rounding (1e-15 after a whole episode; the
        # env decodes R6D by Gram-Schmidt anyway), and a zero action leaves the command exact.
        self.pose = se3.make_pose(se3.exp_so3(dw) @ T[:3, :3], np.clip(T[:3, 3] + dp, self.low, self.high))
        return se3.pose_to_pose9(self.pose)


def observed_target_rotation(obs: dict) -> np.ndarray:
    """R_b^t from an observation: the calibration T_b^c times the estimated T_c^t."""
    T_b_c = np.asarray(obs["T_base_camera"], dtype=np.float64).reshape(4, 4)
    return T_b_c[:3, :3] @ se3.r6d_to_rot(obs["target_pose"][3:])


class DeltaPoseAction(gym.ActionWrapper):
    """Bounded increments of the commanded tool-centre-point pose, in the observed target frame.

    An action ``a`` in ``Box(-1, 1, (6,))`` is a translation ``a[:3]`` and a rotation vector
    ``a[3:]``, each scaled by its limit and clipped to norm 1 first: the tool moves by at most
    ``max_translation_mm`` and turns by at most ``max_rotation_deg`` per control step, in any
    direction; an action whose part has norm >= 1 moves by the limit exactly. Both are
    expressed in the target frame as the policy sees it, T_b^t = T_b^c T_c^t from the last
    observation's ``T_base_camera`` and ``target_pose`` (estimated, not the truth; ``info``
    is never read): +z moves along the hole axis, out of the hole. The rotation turns the
    tool about its own centre point.

    The increment is applied to the last *commanded* pose, not to the reported ``ee_pose``:
    the position servos hold the arm short of its command (sag under gravity, the compliance
    module's deflection in contact, the encoders' repeatability error in the report), so
    adding to the reported pose would re-command each step where the arm had sagged to, and
    a zero action would creep by one sag per step. On the command, a zero action holds the
    arm still. The command starts at the reported ``ee_pose`` of the reset observation (the
    only pose of the hand the policy has), and its position is kept inside the env's
    workspace (the absolute action's box), so it cannot wind up beyond a wall where
    increments back would have no effect for many steps.
    """

    def __init__(self, env: gym.Env, max_translation_mm: float = MAX_TRANSLATION_MM,
                 max_rotation_deg: float = MAX_ROTATION_DEG):
        super().__init__(env)
        missing = [k for k in _OBSERVED_FRAMES if k not in env.observation_space.spaces]
        if missing:
            raise ValueError(f"DeltaPoseAction needs the observation keys {missing}")
        if env.action_space.shape != (9,):
            raise ValueError(f"DeltaPoseAction wraps an absolute pose action (9,), got {env.action_space.shape}")
        self.command = DeltaPoseCommand(env.action_space.low[:3], env.action_space.high[:3],
                                        max_translation_mm, max_rotation_deg)
        self.action_space = spaces.Box(-1.0, 1.0, (6,), dtype=np.float32)
        self._obs: dict | None = None

    @property
    def commanded_pose(self) -> np.ndarray:
        """T_b^e last commanded (4x4)."""
        if self.command.pose is None:
            raise RuntimeError("call reset() first")
        return self.command.pose.copy()

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self._obs = obs
        self.command.reset(obs)
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        self._obs = obs
        return obs, reward, terminated, truncated, info

    def action(self, action) -> np.ndarray:
        return self.command.apply(action, self._obs)


def _clip_unit_norm(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 1.0 else v


def flat_observation(obs: dict, keys=RL_OBSERVATION_KEYS) -> np.ndarray:
    """``keys`` of a ``Dict`` observation as one float32 vector, in the order of ``keys``."""
    return np.concatenate([np.asarray(obs[k], dtype=np.float32).ravel() for k in keys])


def flatten_pose_observation(env: gym.Env, keys=RL_OBSERVATION_KEYS) -> gym.Env:
    """The observation as ``flat_observation`` gives it: with the default keys 58 float32
    values, ``rel_pose``, ``source_pose``, ``target_pose``, ``ee_pose`` (9 each),
    ``T_base_camera`` (16), ``wrist_ft`` (6). Float32: SB3's networks are float32, and it
    halves a replay buffer."""
    keys = tuple(keys)
    space = env.observation_space
    low = flat_observation({k: space[k].low for k in keys}, keys)
    high = flat_observation({k: space[k].high for k in keys}, keys)
    flat_space = spaces.Box(low, high, dtype=np.float32)
    return TransformObservation(env, lambda obs: flat_observation(obs, keys), flat_space)


# For gymnasium.make_vec(id, num_envs, vectorization_mode="sync", wrappers=RL_WRAPPERS, reward_type="dense").
RL_WRAPPERS = (DeltaPoseAction, flatten_pose_observation)


def make_rl_env(env_id: str, **kwargs) -> gym.Env:
    """``gymnasium.make(env_id)`` with the dense reward, delta-pose actions and the flat
    observation (the settings of an RL baseline; ``kwargs`` go to the env)."""
    env = gym.make(env_id, **({"reward_type": "dense"} | kwargs))
    for wrap in RL_WRAPPERS:
        env = wrap(env)
    return env
