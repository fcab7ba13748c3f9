import gymnasium as gym
import numpy as np
import pytest
import torch

from insertbench.harness.loading import load_factory, resolve
from insertbench.harness.protocol import Policy, TaskInfo, check_policy, obs_mode_for
from insertbench.policies.posedp.checkpoint import save_checkpoint as save_posedp_checkpoint
from insertbench.policies.posedp.config import PoseDPConfig
from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.posedp.normalizer import PoseNormalizer
from insertbench.policies.rise import RisePolicy, make_policy
from insertbench.policies.rise.checkpoint import save_checkpoint
from insertbench.policies.rise.model import RiseModel
from insertbench.policies.rise.normalizer import RiseNormalizer
from rise_helpers import tiny_config

TASK = "InsertBench/MetalPart-0.28mm-v1"
# Camera-frame points about 0.5 m in front of the camera; end-effector targets over the fixture.
NORMALIZER = RiseNormalizer((0.0, 0.0, 0.5), 0.05, PoseNormalizer((0.4, -0.05, 0.1), (0.5, 0.05, 0.2)))


def _task_info(env_id=TASK, seed=0):
    env = gym.make(env_id)
    return TaskInfo(env_id=env_id, split="id", control_hz=env.unwrapped.control_hz, obs_mode="pose+pointcloud",
                    action_space=env.action_space, seed=seed)


def _untrained(seed=0, **overrides):
    torch.manual_seed(seed)
    return RiseModel(tiny_config(**overrides)).eval()


@pytest.fixture(scope="module")
def clouds():
    """Three observed point clouds of the task (three seeds)."""
    env = gym.make(TASK, obs_mode="pose+pointcloud")
    return [env.reset(seed=s)[0]["pointcloud"] for s in range(3)]


def test_the_policy_reads_the_point_cloud_only_and_the_harness_renders_it(clouds):
    policy = RisePolicy(_untrained(), NORMALIZER)
    assert isinstance(policy, Policy)
    assert check_policy(policy) == ("pointcloud",) and obs_mode_for(policy.observations) == "pose+pointcloud"


def test_it_executes_n_action_steps_of_a_chunk_then_predicts_again(clouds, monkeypatch):
    policy = RisePolicy(_untrained(), NORMALIZER, n_action_steps=3)
    policy.reset(_task_info(seed=4))
    calls = []
    real = policy.predict_actions
    monkeypatch.setattr(policy, "predict_actions", lambda c, g=None: calls.append(1) or real(c, g))
    actions = [policy.act({"pointcloud": clouds[0]}) for _ in range(7)]
    assert len(calls) == 3  # steps 0, 3, 6
    policy.generator.manual_seed(0)
    chunk = real(clouds[0][None], [torch.Generator().manual_seed(4)])[0]
    np.testing.assert_array_equal(np.stack(actions[:3]), chunk[:3])  # the first chunk's first three targets
    R = np.stack([actions[0][3:6], actions[0][6:]])
    np.testing.assert_allclose(R @ R.T, np.eye(2), atol=1e-12)  # orthonormal R6D


def test_reset_reseeds_the_sampler(clouds):
    policy = RisePolicy(_untrained(), NORMALIZER)
    obs = {"pointcloud": clouds[0]}
    policy.reset(_task_info(seed=5))
    a = policy.act(obs)
    policy.reset(_task_info(seed=5))
    np.testing.assert_array_equal(policy.act(obs), a)
    policy.reset(_task_info(seed=6))
    assert np.abs(policy.act(obs) - a).max() > 0


def test_act_batch_acts_for_each_episode_as_act_does_alone(clouds):
    model = _untrained()
    batched = RisePolicy(model, NORMALIZER, n_action_steps=2)
    batched.reset_batch([_task_info(seed=s) for s in (11, 12, 13)])
    alone = []
    for s in (11, 12, 13):
        alone.append(RisePolicy(model, NORMALIZER, n_action_steps=2))
        alone[-1].reset(_task_info(seed=s))
    for step in range(3):
        views = [None if (i == 1 and step > 0) else {"pointcloud": c} for i, c in enumerate(clouds)]
        actions = batched.act_batch(views)
        for i, view in enumerate(views):
            if view is None:
                assert np.isnan(actions[i]).all()
            else:
                np.testing.assert_allclose(actions[i], alone[i].act(view), rtol=0, atol=1e-5)
    assert np.abs(actions[0] - actions[2]).max() > 1e-4
    with pytest.raises(ValueError, match="2 observations for 3 slots"):
        batched.act_batch(views[:2])


def test_a_cloud_of_another_size_is_refused(clouds):
    policy = RisePolicy(_untrained(), NORMALIZER)
    with pytest.raises(ValueError, match="1024, 3"):
        policy.predict_actions(clouds[0][None, :512])


def test_a_checkpoint_refuses_a_task_it_was_not_trained_on(tmp_path):
    path = save_checkpoint(tmp_path / "usbc.safetensors", _untrained(), NORMALIZER, {"env_id": "InsertBench/USBC-v1"})
    with pytest.raises(ValueError, match="trained on InsertBench/USBC-v1, not InsertBench/MetalPart-0.28mm-v1"):
        make_policy(str(path)).reset(_task_info())


def test_a_folder_gives_each_task_the_model_trained_on_it(tmp_path, clouds):
    for name, env_id, seed in (("usbc", "InsertBench/USBC-v1", 0), ("metal", TASK, 1)):
        save_checkpoint(tmp_path / f"{name}.safetensors", _untrained(seed), NORMALIZER, {"env_id": env_id})
    folder = make_policy(str(tmp_path))
    folder.reset(_task_info(seed=3))
    single = make_policy(str(tmp_path / "metal.safetensors"))
    single.reset(_task_info(seed=3))
    np.testing.assert_array_equal(folder.act({"pointcloud": clouds[0]}), single.act({"pointcloud": clouds[0]}))
    with pytest.raises(ValueError, match="no checkpoint trained on InsertBench/Plug-v1"):
        folder.reset(_task_info("InsertBench/Plug-v1"))


def test_the_harness_finds_the_factory_by_entry_point(tmp_path):
    path = str(save_checkpoint(tmp_path / "r.safetensors", _untrained(), NORMALIZER))
    assert resolve("rise").target == "insertbench.policies.rise:make_policy"
    policy = load_factory(resolve("rise").target)(path, n_action_steps=4, num_inference_steps=5)
    assert isinstance(policy, RisePolicy) and (policy.n_action_steps, policy.num_inference_steps) == (4, 5)


def test_factory_refuses_no_checkpoint_and_a_posedp_one(tmp_path):
    with pytest.raises(ValueError, match="needs a trained checkpoint"):
        make_policy(None)
    path = save_posedp_checkpoint(tmp_path / "posedp.safetensors", PoseDiffusionModel(PoseDPConfig()),
                                  PoseNormalizer((-0.01,) * 3, (0.01,) * 3))
    with pytest.raises(ValueError, match="expected 'insertbench.rise/1'"):
        make_policy(str(path))
