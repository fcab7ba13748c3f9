"""One ``pose+rgbd`` demonstration for RPDP's tests: the same episode as the pose-only
``expert_demo`` (tests/policies/conftest.py: the same task, seed and expert), recorded with
the crops, once per session."""

import gymnasium as gym
import pytest

from insertbench.demos import DemoConfig, generate_demos
from policy_test_data import dataset_folder

# tests/policies/conftest.py's DEMO_CONFIG with the crops.
RGBD_CONFIG = DemoConfig("InsertBench/MetalPart-0.03mm-v1", n=1, seed=0, pose_noise="none", human_like=None,
                         obs_mode="pose+rgbd")


@pytest.fixture(scope="session")
def rgbd_demo():
    (demo,) = generate_demos(RGBD_CONFIG).demos
    return demo


@pytest.fixture(scope="session")
def K_full():
    env = gym.make(RGBD_CONFIG.env_id, disable_env_checker=True)
    K = env.unwrapped.camera_intrinsics()
    env.close()
    return K


@pytest.fixture(scope="session")
def rgbd_dataset(rgbd_demo, tmp_path_factory):
    """``rgbd_demo`` saved as a Minari dataset; its folder (what ``--dataset`` takes)."""
    return dataset_folder(RGBD_CONFIG, rgbd_demo, tmp_path_factory)
