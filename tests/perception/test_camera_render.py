"""The front and wrist cameras' frames (obs_modes "images", "images+depth"), through the environment."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import insertbench  # noqa: F401
from insertbench.env import IMAGE_SIZE
from insertbench.perception.visibility import RENDERED_GROUPS
from insertbench.sim.camera import camera_pose_cv, intrinsics
from insertbench.sim.scene import SOURCE_BODIES
from perception_helpers import ENV_ID, make, ray_depths


def test_images_modes_add_both_cameras_at_the_default_size():
    env, obs, _ = make(obs_mode="images+depth")
    W, H = IMAGE_SIZE
    assert (W, H) == (128, 96)
    for camera in ("front", "wrist"):
        assert obs[f"{camera}_rgb"].shape == (H, W, 3) and obs[f"{camera}_rgb"].dtype == np.uint8
        assert obs[f"{camera}_depth"].shape == (H, W) and obs[f"{camera}_depth"].dtype == np.float32
        assert obs[f"{camera}_rgb"].flags.c_contiguous and obs[f"{camera}_depth"].flags.c_contiguous
        assert env.observation_space[f"{camera}_rgb"].contains(obs[f"{camera}_rgb"])
    assert not {"rgb", "goal_rgb", "pointcloud"} & set(obs)  # the crop's keys are pose+rgbd's
    # Two different views, not one frame twice.
    assert np.mean(np.abs(obs["front_rgb"].astype(float) - obs["wrist_rgb"])) > 10.0
    # "images": the same colour frames, no depth (nor its noise draws).
    env_rgb, obs_rgb, _ = make(obs_mode="images")
    assert set(obs_rgb) == set(env_rgb.observation_space.spaces) and not {"front_depth", "wrist_depth"} & set(obs_rgb)
    assert np.array_equal(obs_rgb["front_rgb"], obs["front_rgb"]) and np.array_equal(obs_rgb["wrist_rgb"],
                                                                                      obs["wrist_rgb"])


@pytest.mark.parametrize("camera", ["front", "wrist"])
def test_depth_is_the_distance_a_ray_through_each_pixel_centre_travels(camera):
    """Every 4th pixel against mj_ray from the camera: the frame is the camera's whole view
    at image_size (its intrinsics at that size), the depth metric along the optical axis."""
    W, H = 80, 60
    env, obs, _ = make(pose_noise="none", obs_mode="images+depth", image_size=(W, H))
    cam = {"front": env.ids.camera, "wrist": env.ids.wrist_camera}[camera]
    K = intrinsics(env.model, cam, W, H)
    v, u, hit, depth = ray_depths(env, cam, K, W, H)
    error = obs[f"{camera}_depth"][v, u][hit] - depth[hit]
    assert hit.mean() > 0.5  # the front view's top rows look past the table
    assert np.all(obs[f"{camera}_depth"][v, u][~hit] > 5.0)  # nothing there: the far plane
    assert np.median(np.abs(error)) < 1e-5 and np.mean(np.abs(error) < 1e-4) > 0.95, np.percentile(error, [5, 50, 95])


def test_wrist_camera_sees_the_held_part_where_it_projects():
    """The part's tip (the source origin) lies in the lower half of the wrist view (the
    tool-centre point is 14.3 deg below the optical axis), and the ray through that pixel
    ends on the part at the depth the frame reads."""
    env, obs, info = make(pose_noise="none", obs_mode="images+depth")
    W, H = IMAGE_SIZE
    K = intrinsics(env.model, env.ids.wrist_camera, W, H)
    T_b_c = camera_pose_cv(env.model, env.data, env.ids.wrist_camera)
    p_c = (np.linalg.inv(T_b_c) @ info["T_base_source"])[:3, 3]
    u, v = (K @ p_c)[:2] / p_c[2]
    assert 0 <= u < W and H / 2 < v < H
    ray_c = np.array([(int(u) + 0.5 - K[0, 2]) / K[0, 0], (int(v) + 0.5 - K[1, 2]) / K[1, 1], 1.0])
    ray_w = T_b_c[:3, :3] @ ray_c
    geom = np.zeros(1, np.int32)
    dist = mujoco.mj_ray(env.model, env.data, T_b_c[:3, 3], ray_w / np.linalg.norm(ray_w), RENDERED_GROUPS, 1, -1,
                         geom)
    source_bodies = [env.model.body(n).id for n in SOURCE_BODIES]
    assert env.model.geom_bodyid[geom[0]] in source_bodies
    assert obs["wrist_depth"][int(v), int(u)] == pytest.approx(dist / np.linalg.norm(ray_c), abs=1e-4)
    assert p_c[2] - 0.02 < obs["wrist_depth"][int(v), int(u)] <= p_c[2] + 1e-3  # at most the part's girth nearer


def test_images_leave_the_pose_observations_and_the_episode_unchanged():
    """Same seed: the pose keys are identical, bit for bit, with and without the images,
    over a few steps (the images draw their noise from their own generator)."""
    env_p, obs_p, _ = make(obs_mode="pose")
    env_i, obs_i, _ = make(obs_mode="images+depth")
    for _ in range(3):
        for key in obs_p:
            assert np.array_equal(obs_p[key], obs_i[key]), key
        action = obs_p["ee_pose"] + np.r_[0.0, 0.0, -0.002, np.zeros(6)]
        obs_p, *_ = env_p.step(action)
        obs_i, *_ = env_i.step(action)


def test_images_are_deterministic_and_depth_is_noisy():
    _, a, _ = make(obs_mode="images+depth")
    _, b, _ = make(obs_mode="images+depth")
    _, clean, _ = make(obs_mode="images+depth", pose_noise="none")
    for key in ("front_rgb", "front_depth", "wrist_rgb", "wrist_depth"):
        assert np.array_equal(a[key], b[key]), key
    valid = (a["wrist_depth"] > 0) & (clean["wrist_depth"] > 0)
    assert 0 < np.std((a["wrist_depth"] - clean["wrist_depth"])[valid]) < 5e-3


def test_all_mode_has_the_crop_and_both_cameras():
    _, obs, _ = make(obs_mode="all")
    assert {"rgb", "depth", "goal_rgb", "pointcloud", "front_rgb", "wrist_depth"} <= set(obs)


@pytest.mark.parametrize("size", [(128,), (4, 96), (128.0, 96), (True, 96)])
def test_bad_image_size_raises(size):
    with pytest.raises(ValueError, match="image_size"):
        gym.make(ENV_ID, obs_mode="images", image_size=size)
