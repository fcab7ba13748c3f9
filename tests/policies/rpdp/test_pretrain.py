import copy

import gymnasium as gym
import numpy as np
import pytest
import torch

import insertbench  # noqa: F401
from insertbench import se3
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.image_encoder import GoalConditionedRGBDEncoder
from insertbench.policies.rpdp.pretrain import (TRANSLATION_UNIT_M, PretrainConfig, load_encoder, pretrain,
                                                random_delta, render_pair, save_encoder)

ENV_ID = "InsertBench/USBC-v1"


@pytest.fixture(scope="module")
def env():
    env = gym.make(ENV_ID, split="id", obs_mode="pose+rgbd", crop_size=32, disable_env_checker=True)
    yield env
    env.close()


def test_target_is_the_true_delta_of_the_placed_part(env):
    K = env.unwrapped.camera_intrinsics()
    rng = np.random.default_rng(4)
    requested = random_delta(copy.deepcopy(rng), env.unwrapped.task_spec.insertion_depth_mm)
    current, goal, target = render_pair(env, 7, rng, K)
    # Independently, from the env's info after the placement: T_seated^-1 T_t^s.
    _, info = env.unwrapped.observe()
    T_t_s = se3.inverse(info["T_base_target"]) @ info["T_base_source"]
    seated = se3.make_pose(np.eye(3), (0, 0, -env.unwrapped.task_spec.insertion_depth_mm * 1e-3))
    true = se3.inverse(seated) @ T_t_s
    np.testing.assert_allclose(target[:3] * TRANSLATION_UNIT_M, true[:3, 3], atol=1e-12)
    np.testing.assert_allclose(se3.r6d_to_rot(target[3:]), true[:3, :3], atol=1e-9)
    # ... and it is where the part was asked to go, lifted clear of the port.
    assert np.linalg.norm(true[:3, 3] - requested[:3, 3]) < 0.3e-3
    assert true[2, 3] > env.unwrapped.task_spec.insertion_depth_mm * 1e-3
    assert not np.array_equal(current.rgb, goal.rgb)


def test_pretrain_saves_an_encoder_that_rpdp_loads(tmp_path):
    config = RPDPConfig.for_size("cpu", crop_size=32)
    encoder, record = pretrain([ENV_ID], config, PretrainConfig(steps=3, n_pairs=3, batch_size=2), progress=False)
    assert record["n_samples"] == 3 and np.isfinite(record["final_loss"])
    path = save_encoder(tmp_path / "enc.safetensors", encoder, config, record)
    fresh = GoalConditionedRGBDEncoder(config)
    load_encoder(fresh, path, config)
    for (k, a), b in zip(encoder.state_dict().items(), fresh.state_dict().values()):
        assert torch.equal(a, b), k
    with pytest.raises(ValueError, match="pretrain one at this size"):
        load_encoder(GoalConditionedRGBDEncoder(RPDPConfig.for_size("cpu", crop_size=48)), path,
                     RPDPConfig.for_size("cpu", crop_size=48))
