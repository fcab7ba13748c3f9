"""One demonstration for the policy tests: a scripted-expert episode shaped like
``insertbench.demos.Demo`` (observations["rel_pose"] (T+1, 9), labels (T, h, 9) = the
observed rel_pose at t+1 ... t+h, the last one repeated).

It is recorded with ``pose_noise="none"``: the tests check that the network, the sampler
and the executor reproduce a demonstration, which noisy labels would blur by design.
"""

import types

import gymnasium as gym
import numpy as np
import pytest

import insertbench  # noqa: F401
from insertbench.expert import ScriptedExpert

DEMO_ENV = "InsertBench/MetalPart-0.03mm-v0"
DEMO_SEED = 0


def record_expert_demo(env_id=DEMO_ENV, seed=DEMO_SEED, horizon=20, **env_kwargs):
    env = gym.make(env_id, **env_kwargs)
    obs, info = env.reset(seed=seed, options={"split": "train"})
    expert = ScriptedExpert(env.unwrapped.control_hz)
    rel_pose, actions = [obs["rel_pose"]], []
    while True:
        actions.append(expert.act(info))
        obs, _, terminated, truncated, info = env.step(actions[-1])
        rel_pose.append(obs["rel_pose"])
        if terminated or truncated:
            break
    assert info["is_success"], "the expert failed to record the fixture demo"
    rel_pose = np.array(rel_pose)
    T = len(actions)
    future = np.minimum(np.arange(T)[:, None] + np.arange(1, horizon + 1)[None, :], T)
    return types.SimpleNamespace(seed=seed, observations={"rel_pose": rel_pose}, actions=np.array(actions),
                                 labels=rel_pose[future])


@pytest.fixture(scope="session")
def expert_demo():
    return record_expert_demo(pose_noise="none")
