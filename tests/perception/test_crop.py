"""RGBD crops, the goal image and point clouds (obs_mode), through the environment."""

import dataclasses

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import insertbench  # noqa: F401
from insertbench import se3
from insertbench.perception import PROFILES
from insertbench.perception.crop import crop_intrinsics
from insertbench.sim.camera import intrinsics
from perception_helpers import ENV_ID, make, ray_depths


def project(env, info, points_obj, T_b_o):
    K = intrinsics(env.model, env.ids.camera, 640, 480)
    p_c = (se3.inverse(info["T_base_camera_true"]) @ T_b_o @ np.c_[points_obj, np.ones(len(points_obj))].T)[:3]
    uv = (K @ p_c)[:2] / (K @ p_c)[2]
    return uv.T, p_c[2]


def test_crop_contains_both_objects():
    env, obs, info = make(pose_noise="none", obs_mode="pose+rgbd")
    u0, v0, u1, v1 = obs["crop_box"]
    assert u1 - u0 == pytest.approx(v1 - v0) and obs["rgb"].shape == (96, 96, 3)
    assert all(obs[k].flags.c_contiguous for k in ("rgb", "depth", "goal_rgb", "goal_depth"))  # torch.from_numpy
    for corners, T in ((env._source_corners, info["T_base_source"]), (env._target_corners, info["T_base_target"])):
        uv, _ = project(env, info, corners, T)
        assert np.all(uv[:, 0] >= u0) and np.all(uv[:, 0] <= u1) and np.all(uv[:, 1] >= v0) and np.all(uv[:, 1] <= v1)


def test_depth_matches_the_geometry():
    env, obs, info = make(pose_noise="none", obs_mode="pose+rgbd")
    u0, v0, u1, _ = obs["crop_box"]
    scale = 96 / (u1 - u0)
    spec = env.task_spec
    on_top = np.array([[0.0, (spec.hole_y_mm / 2 + spec.chamfer_mm + 4.0) * 1e-3, 0.0]])  # the fixture's face
    uv, z = project(env, info, on_top, info["T_base_target"])
    col, row = int((uv[0, 0] - u0) * scale), int((uv[0, 1] - v0) * scale)
    assert obs["depth"][row, col] == pytest.approx(z[0], abs=2e-3)


@pytest.mark.parametrize("env_id", ["InsertBench/Plug-v1", "InsertBench/USBC-v1"])
def test_depth_is_the_distance_a_ray_through_each_pixel_centre_travels(env_id):
    """Every 4th pixel of the crop against mj_ray (rendered geom groups) along the ray
    through its centre. A multisampled depth buffer would read 0.7-0.9 mm short."""
    env, obs, info = make(env_id, pose_noise="none", obs_mode="pose+rgbd")
    K = crop_intrinsics(intrinsics(env.model, env.ids.camera, 640, 480), obs["crop_box"], 96)
    v, u, hit, depth = ray_depths(env, env.ids.camera, K, 96, 96)
    error = obs["depth"][v, u][hit] - depth[hit]
    assert hit.mean() > 0.9
    assert np.median(np.abs(error)) < 1e-5 and np.mean(np.abs(error) < 1e-4) > 0.95, np.percentile(error, [5, 50, 95])


def test_point_cloud_lies_on_the_objects():
    env, obs, info = make(pose_noise="none", obs_mode="pose+pointcloud")
    pts = obs["pointcloud"]
    assert pts.shape == (1024, 3) and np.all(pts[:, 2] > 0.2)
    T_b_c = info["T_base_camera_true"]
    near = np.zeros(len(pts), bool)
    for corners, T_b_o in ((env._source_corners, info["T_base_source"]), (env._target_corners, info["T_base_target"])):
        local = (pts @ T_b_c[:3, :3].T + T_b_c[:3, 3] - T_b_o[:3, 3]) @ T_b_o[:3, :3]
        near |= np.all((local >= corners.min(0) - 6e-3) & (local <= corners.max(0) + 6e-3), axis=1)
    assert near.all()


def test_goal_image_is_rendered_without_disturbing_the_episode():
    env, obs, info = make(pose_noise="none", obs_mode="pose+rgbd")
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    before = np.zeros(mujoco.mj_stateSize(env.model, spec))
    mujoco.mj_getState(env.model, env.data, before, spec)
    T_e_s = se3.inverse(info["T_base_ee"]) @ info["T_base_source"]
    goal = env._render_goal(info["T_base_target"], T_e_s)
    after = np.zeros_like(before)
    mujoco.mj_getState(env.model, env.data, after, spec)
    assert np.array_equal(before, after)
    # The same seated scene as at reset (the grasp has settled by a few um since), not the current one.
    assert np.mean(np.abs(goal[0].astype(float) - obs["goal_rgb"])) < 2.0
    assert np.mean(np.abs(obs["goal_rgb"].astype(float) - obs["rgb"])) > 5.0


def test_depth_noise_and_determinism():
    env, obs, _ = make(pose_noise="foundationpose", obs_mode="all")
    env2, obs2, _ = make(pose_noise="foundationpose", obs_mode="all")
    assert np.array_equal(obs["depth"], obs2["depth"]) and np.array_equal(obs["pointcloud"], obs2["pointcloud"])
    clean_profile = dataclasses.replace(PROFILES["foundationpose"], depth_sigma=(0.0, 0.0), depth_edge_dropout=0.0)
    _, clean_obs, _ = make(pose_noise=clean_profile, obs_mode="all")
    valid = (clean_obs["depth"] > 0) & (obs["depth"] > 0)
    assert 0 < np.std((obs["depth"] - clean_obs["depth"])[valid]) < 5e-3


def test_bad_obs_mode_raises():
    with pytest.raises(ValueError):
        gym.make(ENV_ID, obs_mode="rgb")
