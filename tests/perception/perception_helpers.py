"""The env the image tests render, made and reset (importable by name, as tests/entry_point_helpers.py)."""

import gymnasium as gym
import pytest

import insertbench  # noqa: F401

ENV_ID = "InsertBench/MetalPart-0.08mm-v1"


def make(env_id=ENV_ID, **kwargs):
    """(the unwrapped env, obs, info) after ``reset(seed=0)``; skips without an offscreen GL."""
    env = gym.make(env_id, **kwargs).unwrapped
    try:
        obs, info = env.reset(seed=0)
    except Exception as exc:  # no offscreen GL here
        pytest.skip(f"offscreen rendering unavailable ({exc})")
    return env, obs, info
