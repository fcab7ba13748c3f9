"""The env the image tests render, made and reset (importable by name, as tests/entry_point_helpers.py)."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import insertbench  # noqa: F401
from insertbench.perception.visibility import RENDERED_GROUPS
from insertbench.sim.camera import camera_pose_cv

ENV_ID = "InsertBench/MetalPart-0.08mm-v1"


def make(env_id=ENV_ID, **kwargs):
    """(the unwrapped env, obs, info) after ``reset(seed=0)``; skips without an offscreen GL."""
    env = gym.make(env_id, **kwargs).unwrapped
    try:
        obs, info = env.reset(seed=0)
    except Exception as exc:  # no offscreen GL here
        pytest.skip(f"offscreen rendering unavailable ({exc})")
    return env, obs, info


def ray_depths(env, camera_id: int, K: np.ndarray, width: int, height: int, every: int = 4):
    """(v, u, hit, depth) of every ``every``-th pixel of an image with intrinsics ``K``: the
    distance along the optical axis at which mj_ray (rendered geom groups) through the
    pixel's centre ends (``hit`` False where it ends nowhere)."""
    T_b_c = camera_pose_cv(env.model, env.data, camera_id)
    v, u = np.mgrid[0:height:every, 0:width:every].reshape(2, -1)
    rays_c = np.stack([(u + 0.5 - K[0, 2]) / K[0, 0], (v + 0.5 - K[1, 2]) / K[1, 1], np.ones(len(u))], axis=1)
    rays_w = rays_c @ T_b_c[:3, :3].T
    lengths = np.linalg.norm(rays_w, axis=1)
    geom, dist = np.zeros(len(u), np.int32), np.zeros(len(u))
    mujoco.mj_multiRay(env.model, env.data, T_b_c[:3, 3], (rays_w / lengths[:, None]).ravel(), RENDERED_GROUPS, 1,
                       -1, geom, dist, None, len(u), 10.0)
    return v, u, geom >= 0, dist / lengths  # distance along the ray -> along the optical axis
