"""The native vector env: SyncVectorEnv's episodes, bit for bit, with its physics threaded."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import insertbench  # noqa: F401
from insertbench.tasks import registered_ids
from insertbench.vector_env import InsertionVectorEnv

SHORT = 8  # steps per episode: autoresets come within a few dozen steps


def assert_identical(native, reference, path="step"):
    """Equal values, dtypes and shapes, NaN where NaN, the same info keys and masks."""
    if isinstance(reference, (tuple, list)):
        assert len(native) == len(reference), path
        for i, (a, b) in enumerate(zip(native, reference)):
            assert_identical(a, b, f"{path}[{i}]")
    elif isinstance(reference, dict):
        assert native.keys() == reference.keys(), (path, set(native) ^ set(reference))
        for key in reference:
            assert_identical(native[key], reference[key], f"{path}/{key}")
    else:
        a, b = np.asarray(native), np.asarray(reference)
        assert (a.dtype, a.shape) == (b.dtype, b.shape), path
        if a.dtype == object:  # None, strings, SAME_STEP's final observations (dicts)
            for i, (x, y) in enumerate(zip(a.ravel(), b.ravel())):
                if x is None or isinstance(x, str):
                    assert x == y, (path, a, b)
                else:
                    assert_identical(x, y, f"{path}[{i}]")
        else:
            assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), (path, a, b)


def descend(obs, t):
    """A deterministic command: the reported hand pose, lowered and swayed a little."""
    action = obs["ee_pose"].copy()
    action[:, 2] -= 0.002
    action[:, 0] += 0.001 * np.sin(t + np.arange(len(action)))
    return action


def make_pair(env_id, n, nthread=2, **kwargs):
    native = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", nthread=nthread, **kwargs)
    sync = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": kwargs.pop("autoreset_mode", AutoresetMode.NEXT_STEP)},
                        **kwargs)
    return native, sync


@pytest.mark.parametrize("env_id", ["InsertBench/MetalPart-0.28mm-v1", "InsertBench/USBC-v1"])
def test_episodes_equal_sync_vector_env_bit_for_bit_across_autoresets(env_id):
    native, sync = make_pair(env_id, 3, max_episode_steps=SHORT)
    try:
        assert isinstance(native, InsertionVectorEnv) and native.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        out = native.reset(seed=[11, 12, 13])
        assert_identical(out, sync.reset(seed=[11, 12, 13]), "reset")
        obs, ended, resets = out[0], np.zeros(3, bool), 0
        for t in range(3 * SHORT + 2):
            if t == 3:  # env 1 starts over: its episodes end at other steps than the others'
                mask = np.array([False, True, False])
                out = native.reset(seed=[None, 21, None], options={"reset_mask": mask})
                assert_identical(out, sync.reset(seed=[None, 21, None], options={"reset_mask": mask}), "masked reset")
                obs, ended = out[0], ended & ~mask
            out = native.step(descend(obs, t))
            assert_identical(out, sync.step(descend(obs, t)), f"step {t}")
            obs, reward, terminated, truncated, info = out
            assert np.all(reward[ended] == 0) and not np.any((terminated | truncated)[ended])  # autoreset steps
            resets += ended.sum()
            ended = terminated | truncated
            assert info["physics_valid"].all()
        assert resets == 6  # every env autoreset twice, env 1 at other steps than the others
    finally:
        native.close()
        sync.close()


def test_same_step_autoreset_reports_the_final_observation_as_sync_does():
    native, sync = make_pair("InsertBench/MetalPart-0.28mm-v1", 2, nthread=1, max_episode_steps=3,
                             autoreset_mode=AutoresetMode.SAME_STEP)  # one thread: the calling thread's physics
    try:
        obs, _ = native.reset(seed=4)
        sync.reset(seed=4)
        for t in range(4):
            out = native.step(descend(obs, t))
            assert_identical(out, sync.step(descend(obs, t)), f"step {t}")
            obs, _, _, truncated, info = out
            assert truncated.all() == (t == 2) and ("final_obs" in info) == (t == 2)
        assert info["sim_time_s"][0] == pytest.approx(1 / 30)  # the new episode's first step
    finally:
        native.close()
        sync.close()


def test_every_id_registers_the_native_vector_env_as_its_default():
    ids = [*registered_ids(), "InsertBench/MetalPart-v1"]
    assert all(gym.spec(env_id).vector_entry_point == "insertbench.registered_env:make_vector_env" for env_id in ids)
    envs = gym.make_vec("InsertBench/Plug-v1", num_envs=2)  # no mode given: the vector entry point
    try:
        assert isinstance(envs, InsertionVectorEnv) and envs.max_episode_steps == 900 and envs.nthread <= 2
        assert envs.observation_space["rel_pose"].shape == (2, 9) and envs.action_space.shape == (2, 9)
    finally:
        envs.close()


def test_refuses_task_kwargs_and_bad_sizes_as_the_single_env_does():
    with pytest.raises(ValueError, match="another task"):
        gym.make_vec("InsertBench/MetalPart-0.28mm-v1", num_envs=2, vectorization_mode="vector_entry_point",
                     clearance_mm=0.1)
    for bad in ({"num_envs": 0}, {"num_envs": 2, "nthread": 0}, {"num_envs": 2, "max_episode_steps": True}):
        with pytest.raises(ValueError, match="positive whole number"):
            gym.make_vec("InsertBench/MetalPart-0.28mm-v1", vectorization_mode="vector_entry_point", **bad)


def test_a_bad_action_row_moves_no_env():
    envs = gym.make_vec("InsertBench/MetalPart-0.28mm-v1", num_envs=2, vectorization_mode="vector_entry_point")
    try:
        obs, _ = envs.reset(seed=0)
        before = [env.data.qpos.copy() for env in envs.envs]
        action = obs["ee_pose"].copy()
        action[1, 0] = np.nan
        with pytest.raises(ValueError, match=r"rows \[1\]"):
            envs.step(action)
        with pytest.raises(ValueError, match=r"shape \(2, 9\)"):
            envs.step(action[:1])
        assert all(np.array_equal(env.data.qpos, q) and env.data.time == 0.0 for env, q in zip(envs.envs, before))
        _, _, _, _, info = envs.step(obs["ee_pose"])  # and it goes on from there
        assert np.all(info["sim_time_s"] == pytest.approx(1 / 30))
    finally:
        envs.close()


def test_autoreset_disabled_refuses_to_step_an_ended_episode_until_it_is_reset():
    envs = gym.make_vec("InsertBench/MetalPart-0.28mm-v1", num_envs=2, vectorization_mode="vector_entry_point",
                        max_episode_steps=2, autoreset_mode="Disabled")
    try:
        obs, _ = envs.reset(seed=0)
        for _ in range(2):
            obs, _, _, truncated, _ = envs.step(obs["ee_pose"])
        assert truncated.all()
        with pytest.raises(RuntimeError, match=r"envs \[0, 1\] ended"):
            envs.step(obs["ee_pose"])
        obs, _ = envs.reset(options={"reset_mask": np.array([True, True])})
        _, _, _, truncated, info = envs.step(obs["ee_pose"])
        assert not truncated.any() and np.all(info["sim_time_s"] == pytest.approx(1 / 30))
    finally:
        envs.close()
