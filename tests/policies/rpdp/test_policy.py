import gymnasium as gym
import numpy as np
import pytest
import torch

import insertbench  # noqa: F401
from insertbench.harness.episode import EpisodeJob, run_episode
from insertbench.harness.protocol import check_policy, crop_size_of, obs_mode_for
from insertbench.policies.posedp.normalizer import PoseNormalizer
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.model import RPDPModel
from insertbench.policies.rpdp.policy import RPDPPolicy
from insertbench.policies.rpdp.rgbd import Frame

ENV_ID = "InsertBench/MetalPart-0.08mm-v1"
S = 32


def policy_of(fusion="prgf", goal_source="demo"):
    torch.manual_seed(0)
    model = RPDPModel(RPDPConfig.for_size("cpu", fusion=fusion, crop_size=S))
    goal = Frame(np.full((S, S, 3), 100, np.uint8), np.full((S, S), 0.5, np.float32),
                 np.array([[900.0, 0, 16], [0, 900.0, 16], [0, 0, 1]]), np.array([0.0, 0.0, 0.5]))
    return RPDPPolicy(model, PoseNormalizer((-0.01, -0.01, -0.015), (0.01, 0.01, 0.06)),
                      np.array([[579.4, 0, 320], [0, 579.4, 240], [0, 0, 1]]), goal, goal_source)


def run(policy, max_steps):
    env = gym.make(ENV_ID, obs_mode=obs_mode_for(policy.observations), crop_size=crop_size_of(policy),
                   disable_env_checker=True)
    try:
        return run_episode(env, policy, EpisodeJob(ENV_ID, "id", 0, 11, 12), check_policy(policy),
                           policy.privileged, max_steps=max_steps)
    finally:
        env.close()


def test_declares_its_crops_and_crop_size():
    policy = policy_of()
    assert crop_size_of(policy) == S and not policy.privileged
    assert {"rgb", "depth", "crop_box", "target_pose", "T_base_camera", "rel_pose"} <= set(policy.observations)
    assert "goal_rgb" not in policy.observations  # the stored goal: nothing privileged
    assert obs_mode_for(policy.observations) == "pose+rgbd"
    env_goal = policy_of(goal_source="env")
    assert env_goal.privileged and {"goal_rgb", "goal_depth", "goal_crop_box"} <= set(env_goal.observations)
    with pytest.raises(ValueError, match="goal"):
        policy_of(goal_source="true")


@pytest.mark.parametrize("goal_source", ["demo", "env"])
def test_gate_is_recorded_once_per_predicted_chunk(goal_source):
    policy = policy_of(goal_source=goal_source)
    record = run(policy, max_steps=17)  # chunks of 8: predictions at steps 0, 8, 16
    assert record["failure_class"] != "policy_error", record.get("failure_message")
    # (untrained weights: the episode may end early, dropping the part)
    assert len(policy.gates) == 1 and len(policy.gates[0]) == -(-record["steps"] // 8) >= 1
    assert all(0.0 < g < 1.0 for g in policy.gates[0])


def test_cat_has_no_gate_and_the_same_chunks_for_the_same_seed():
    a, b = policy_of("cat"), policy_of("cat")
    run(a, max_steps=9), run(b, max_steps=9)
    assert a.gates == [[]] and b.gates == [[]]
    obs_env = gym.make(ENV_ID, obs_mode="pose+rgbd", crop_size=S, disable_env_checker=True)
    obs, _ = obs_env.reset(seed=5)
    obs_env.close()
    np.testing.assert_array_equal(a.predict_chunk(obs), b.predict_chunk(obs))


def test_episode_gates_are_one_per_chunk_in_time_and_plot(tmp_path):
    from insertbench.policies.rpdp.gates import episode_gates, gates_figure

    series = episode_gates(policy_of(), ENV_ID, "id", 0, max_steps=9)
    n = len(series["gate"])
    assert n >= 1 and series["time_s"] == [i * 8 / 30 for i in range(n)]
    gates_figure({"MetalPart-0.08mm": series, "again": series}).savefig(tmp_path / "g.png")
    assert (tmp_path / "g.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="no gate"):
        episode_gates(policy_of("cat"), ENV_ID, max_steps=2)
