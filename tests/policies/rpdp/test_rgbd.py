import numpy as np
import torch

from insertbench import se3
from insertbench.perception.crop import crop_intrinsics, point_cloud
from insertbench.policies.rpdp.rgbd import XYZ_CLIP, encoder_input, frame_of, stack_frames, target_in_camera

K_FULL = np.array([[600.0, 0, 320], [0, 600.0, 240], [0, 0, 1]])


def observation(depth, target_c=(0.01, -0.02, 0.5)):
    S = depth.shape[0]
    T_b_c = se3.make_pose(se3.rot_x(np.pi), (0.4, 0.1, 0.9))  # looking down
    T_b_t = T_b_c @ se3.make_pose(se3.rot_z(0.3), target_c)
    return {"rgb": np.full((S, S, 3), 255, np.uint8), "depth": depth.astype(np.float32),
            "crop_box": np.array([300.0, 210.0, 364.0, 274.0]), "target_pose": se3.pose_to_pose9(T_b_t),
            "T_base_camera": T_b_c.reshape(16)}


def test_target_in_camera_inverts_the_camera_pose():
    obs = observation(np.full((8, 8), 0.5))
    np.testing.assert_allclose(target_in_camera(obs), [0.01, -0.02, 0.5], atol=1e-12)


def test_xyz_map_is_the_back_projected_point_about_the_target():
    rng = np.random.default_rng(0)
    S, scale = 16, 0.05
    depth = rng.uniform(0.48, 0.52, (S, S))
    depth[3, 5] = 0.0  # dropped pixel
    obs = observation(depth)
    x = encoder_input(*stack_frames([frame_of(obs, K_FULL)]), scale)[0]
    assert x.shape == (6, S, S) and x.dtype == torch.float32
    np.testing.assert_allclose(x[:3].numpy(), 1.0)  # white, scaled to [0, 1]
    # The same points as the env's point cloud (pixel centres, the crop's pinhole).
    K = crop_intrinsics(K_FULL, obs["crop_box"], S)
    cloud = point_cloud(depth.astype(np.float32), K, int((depth > 0).sum()), np.random.default_rng(1))
    v, u = np.nonzero(depth > 0)
    xyz = x[3:].numpy()[:, v, u].T * scale + [0.01, -0.02, 0.5]
    order = lambda p: p[np.lexsort(p.T[::-1])]  # noqa: E731
    np.testing.assert_allclose(order(xyz), order(cloud), atol=2e-6)
    assert (x[3:, 3, 5] == 0).all()


def test_xyz_map_is_clipped_far_from_the_target():
    obs = observation(np.full((8, 8), 2.0))  # 1.5 m behind the target
    x = encoder_input(*stack_frames([frame_of(obs, K_FULL)]), 0.05)[0]
    assert float(x[5].min()) == XYZ_CLIP
