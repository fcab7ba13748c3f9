"""Envs stepped together with their physics on threads: each env's step, bit for bit, and
no thread left running on an env's physics when a step fails."""

import threading
import time

import gymnasium as gym
import numpy as np
import pytest

import insertbench  # noqa: F401
from insertbench.physics_threads import PhysicsThreads

ENV_ID = "InsertBench/MetalPart-0.28mm-v1"
SEEDS = (21, 22, 23)


def _envs(n):
    return [gym.make(ENV_ID, disable_env_checker=True).unwrapped for _ in range(n)]


def _lowering(obs, t):
    """The reported hand pose, lowered 2 mm and swayed: a command that touches the fixture."""
    action = np.array(obs["ee_pose"], dtype=float)
    action[2] -= 0.002
    action[0] += 0.001 * np.sin(t)
    return action


@pytest.mark.parametrize("nthread", [1, 2, 3])
def test_stepping_together_gives_each_env_s_own_steps_bit_for_bit(nthread):
    alone, together = _envs(len(SEEDS)), _envs(len(SEEDS))
    expected = []
    for env, seed in zip(alone, SEEDS):
        obs, _ = env.reset(seed=seed)
        steps = []
        for t in range(3):
            steps.append(env.step(_lowering(obs, t)))
            obs = steps[-1][0]
        expected.append(steps)
    observations = [env.reset(seed=seed)[0] for env, seed in zip(together, SEEDS)]
    with PhysicsThreads(nthread) as physics:
        for t in range(3):
            results = physics.step(together, [_lowering(obs, t) for obs in observations])
            observations = [r[0] for r in results]
            for steps, (obs, reward, terminated, truncated, info) in zip(expected, results):
                e_obs, e_reward, e_terminated, e_truncated, e_info = steps[t]
                assert all(np.array_equal(obs[k], e_obs[k]) for k in e_obs)
                assert (reward, terminated, truncated) == (e_reward, e_terminated, e_truncated)
                assert info["insertion_depth_mm"] == e_info["insertion_depth_mm"]
                assert info["max_penetration_um"] == e_info["max_penetration_um"]
    assert len({r[4]["lateral_error_mm"] for r in results}) == len(SEEDS)  # three different episodes


def test_a_failing_physics_step_waits_for_the_other_envs_physics():
    envs = _envs(2)
    for env, seed in zip(envs, SEEDS):
        env.reset(seed=seed)
    actions = [env.observe()[0]["ee_pose"] for env in envs]
    finished = threading.Event()

    def fail():
        raise RuntimeError("deliberate physics failure")

    slow_simulate = envs[1].monitor.simulate

    def slow():
        time.sleep(0.5)  # still running when the first env's failure reaches the caller
        slow_simulate()
        finished.set()

    envs[0].monitor.simulate, envs[1].monitor.simulate = fail, slow
    with PhysicsThreads(2) as physics:
        with pytest.raises(RuntimeError, match="deliberate physics failure"):
            physics.step(envs, actions)
        assert finished.is_set()  # step raised only once the second env's physics was done
    assert not [t for t in threading.enumerate() if t.name.startswith("insertbench-physics")]


def test_refuses_a_bad_thread_count_and_unmatched_actions():
    for bad in (0, -1, 1.5, True, None):
        with pytest.raises(ValueError, match="positive whole number"):
            PhysicsThreads(bad)
    with PhysicsThreads(1) as physics, pytest.raises(ValueError, match="one action per env"):
        physics.step(_envs(1), [])
