import tomllib
from importlib import import_module
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from insertbench.harness.protocol import Policy, TaskInfo
from policies.posedp import make_policy
from policies.posedp.checkpoint import save_checkpoint
from policies.posedp.config import PoseDPConfig
from policies.posedp.model import PoseDiffusionModel
from policies.posedp.normalizer import PoseNormalizer
from policies.posedp.policy import PoseDiffusionPolicy

ROOT = Path(__file__).resolve().parents[3]


def _task_info(env, seed=0):
    base = env.unwrapped
    return TaskInfo(env_id=env.spec.id, split="train", control_hz=base.control_hz, obs_mode="pose",
                    action_space=env.action_space, seed=seed)


def _untrained(encoder="disentangled", **kw):
    torch.manual_seed(0)
    return PoseDiffusionModel(PoseDPConfig(encoder=encoder, **kw)), PoseNormalizer((-0.01,) * 3, (0.01, 0.01, 0.06))


def test_policy_satisfies_the_protocol_and_predicts_again_after_n_action_steps(monkeypatch):
    model, norm = _untrained()
    policy = PoseDiffusionPolicy(model, norm, n_action_steps=3)
    assert isinstance(policy, Policy)
    calls = []
    real = policy.predict_chunk
    monkeypatch.setattr(policy.executor, "predict", lambda obs: calls.append(1) or real(obs))
    env = gym.make("InsertBench/Plug-v0")
    obs, _ = env.reset(seed=0)
    policy.reset(_task_info(env))
    for _ in range(7):
        action = policy.act(obs)
        assert action.shape == (9,) and np.isfinite(action).all()
        obs, *_ = env.step(action)
    assert len(calls) == 3  # steps 0, 3, 6


def test_reset_reseeds_the_sampler():
    model, norm = _untrained()
    policy = PoseDiffusionPolicy(model, norm)
    obs = {"rel_pose": np.array([0.001, 0.0, 0.02, 1, 0, 0, 0, 1, 0], dtype=float)}
    env = gym.make("InsertBench/Plug-v0")
    policy.reset(_task_info(env, seed=5))
    a = policy.predict_chunk(obs)
    policy.reset(_task_info(env, seed=5))
    np.testing.assert_array_equal(policy.predict_chunk(obs), a)
    policy.reset(_task_info(env, seed=6))
    assert np.abs(policy.predict_chunk(obs) - a).max() > 0


def test_factory_refuses_a_missing_checkpoint_and_the_other_encoder(tmp_path):
    with pytest.raises(ValueError, match="checkpoint"):
        make_policy(None)
    with pytest.raises(FileNotFoundError):
        make_policy(str(tmp_path / "nothing.safetensors"))
    model, norm = _untrained(encoder="mlp")
    path = save_checkpoint(tmp_path / "spot.safetensors", model, norm)
    with pytest.raises(ValueError, match="'mlp' pose encoder"):
        make_policy(str(path))


def test_factory_applies_overrides(tmp_path):
    model, norm = _untrained()
    path = save_checkpoint(tmp_path / "p.safetensors", model, norm)
    policy = make_policy(str(path), n_action_steps=4, num_inference_steps=5)
    assert policy.executor.n_action_steps == 4 and policy.num_inference_steps == 5
    with pytest.raises(ValueError, match="n_action_steps"):
        make_policy(str(path), n_action_steps=21)


def test_entry_points_name_the_factories():
    eps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["entry-points"]["insertbench.policies"]
    assert {k: eps[k] for k in ("posedp", "spot")} == {"posedp": "policies.posedp:make_policy",
                                                       "spot": "baselines.spot:make_policy"}
    for target in (eps["posedp"], eps["spot"]):
        module, attr = target.split(":")
        assert callable(getattr(import_module(module), attr))
