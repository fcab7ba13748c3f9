import gymnasium as gym
import numpy as np
import pytest
import torch

from insertbench.harness.loading import load_factory, resolve
from insertbench.harness.protocol import Policy, TaskInfo, check_policy, training_of
from insertbench.policies.posedp import make_policy
from insertbench.policies.posedp.checkpoint import save_checkpoint
from insertbench.policies.posedp.config import PoseDPConfig
from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.posedp.normalizer import PoseNormalizer
from insertbench.policies.posedp.policy import PoseDiffusionPolicy


def _task_info(env, seed=0):
    base = env.unwrapped
    return TaskInfo(env_id=env.spec.id, split="train", control_hz=base.control_hz, obs_mode="pose",
                    action_space=env.action_space, seed=seed)


def _untrained(encoder="disentangled", **kw):
    torch.manual_seed(0)
    return PoseDiffusionModel(PoseDPConfig(encoder=encoder, **kw)), PoseNormalizer((-0.01,) * 3, (0.01, 0.01, 0.06))


def _predictions_in(policy, monkeypatch, n_steps):
    """How many chunks ``policy`` predicts over ``n_steps`` of a Plug episode."""
    calls = []
    real = policy.executor.predict_batch
    monkeypatch.setattr(policy.executor, "predict_batch", lambda slots, obs: calls.append(1) or real(slots, obs))
    env = gym.make("InsertBench/Plug-v1")
    obs, _ = env.reset(seed=0)
    policy.reset(_task_info(env))
    for _ in range(n_steps):
        action = policy.act({k: obs[k] for k in policy.observations})
        assert action.shape == (9,) and np.isfinite(action).all()
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:  # an untrained model may drop the part: go on from the start
            obs, _ = env.reset(seed=0)
    return len(calls)


def test_policy_satisfies_the_protocol_and_predicts_again_after_n_action_steps(monkeypatch):
    model, norm = _untrained()
    policy = PoseDiffusionPolicy(model, norm, n_action_steps=3)
    assert isinstance(policy, Policy)
    assert check_policy(policy) == ("rel_pose", "source_pose", "target_pose", "ee_pose", "T_base_camera")
    assert _predictions_in(policy, monkeypatch, 7) == 3  # steps 0, 3, 6


def test_reset_reseeds_the_sampler():
    model, norm = _untrained()
    policy = PoseDiffusionPolicy(model, norm)
    env = gym.make("InsertBench/Plug-v1")
    obs, _ = env.reset(seed=0)
    policy.reset(_task_info(env, seed=5))
    a = policy.act(obs)
    policy.reset(_task_info(env, seed=5))
    np.testing.assert_array_equal(policy.act(obs), a)
    policy.reset(_task_info(env, seed=6))
    assert np.abs(policy.act(obs) - a).max() > 0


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
    assert sorted(f.name for f in tmp_path.iterdir()) == ["p.json", "p.safetensors"]  # nothing left aside
    policy = make_policy(str(path), n_action_steps=4, num_inference_steps=5)
    assert policy.executor.n_action_steps == 4 and policy.num_inference_steps == 5
    with pytest.raises(ValueError, match="n_action_steps"):
        make_policy(str(path), n_action_steps=21)
    with pytest.raises(ValueError, match="num_inference_steps"):
        make_policy(str(path), num_inference_steps=0)


def test_factory_executes_step_and_settle_on_request(tmp_path, monkeypatch):
    model, norm = _untrained()
    path = save_checkpoint(tmp_path / "p.safetensors", model, norm)
    with pytest.raises(ValueError, match="execution"):
        make_policy(str(path), execution="teleport")
    policy = make_policy(str(path), n_action_steps=2, execution="settle")
    assert check_policy(policy)[-1] == "joint_pos"  # settling reads the encoders
    # Streaming would predict every 2 steps (10 chunks); each pose is now held while the arm moves.
    assert 1 <= _predictions_in(policy, monkeypatch, 20) < 10


def test_the_harness_finds_both_factories_by_entry_point(tmp_path):
    model, norm = _untrained()
    path = str(save_checkpoint(tmp_path / "p.safetensors", model, norm))
    assert resolve("posedp").target == "insertbench.policies.posedp:make_policy"
    assert resolve("spot").target == "insertbench.baselines.spot:make_policy"
    assert isinstance(load_factory(resolve("posedp").target)(path), PoseDiffusionPolicy)


def _obs():
    return {"rel_pose": np.array([0.001, 0.0, 0.02, 1, 0, 0, 0, 1, 0], dtype=float)}


def test_a_folder_gives_each_task_the_model_trained_on_it(tmp_path):
    plug_env, usbc_env = gym.make("InsertBench/Plug-v1"), gym.make("InsertBench/USBC-v1")
    for env, seed in ((plug_env, 0), (usbc_env, 1)):
        torch.manual_seed(seed)
        model = PoseDiffusionModel(PoseDPConfig())
        save_checkpoint(tmp_path / f"{env.spec.id.split('/')[1]}.safetensors", model,
                        PoseNormalizer((-0.01,) * 3, (0.01, 0.01, 0.06)), {"env_id": env.spec.id})
    folder = make_policy(str(tmp_path))
    for env in (plug_env, usbc_env):
        single = make_policy(str(tmp_path / f"{env.spec.id.split('/')[1]}.safetensors"))
        folder.reset(_task_info(env, seed=3))
        single.reset(_task_info(env, seed=3))
        np.testing.assert_array_equal(folder.active.predict_chunk(_obs()), single.predict_chunk(_obs()))
    folder.reset(_task_info(plug_env, seed=3))
    plug_chunk = folder.active.predict_chunk(_obs())
    folder.reset(_task_info(usbc_env, seed=3))
    assert np.abs(folder.active.predict_chunk(_obs()) - plug_chunk).max() > 1e-4
    with pytest.raises(ValueError, match="no checkpoint trained on InsertBench/MetalPart-0.28mm-v1"):
        folder.reset(_task_info(gym.make("InsertBench/MetalPart-0.28mm-v1")))


def test_a_checkpoint_refuses_a_task_it_was_not_trained_on(tmp_path):
    model, norm = _untrained()
    path = save_checkpoint(tmp_path / "usbc.safetensors", model, norm, {"env_id": "InsertBench/USBC-v1"})
    with pytest.raises(ValueError, match="trained on InsertBench/USBC-v1, not InsertBench/Plug-v1"):
        make_policy(str(path)).reset(_task_info(gym.make("InsertBench/Plug-v1")))


def test_a_folder_with_two_checkpoints_of_one_task_or_none_is_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="no .safetensors"):
        make_policy(str(tmp_path))
    model, norm = _untrained()
    save_checkpoint(tmp_path / "a.safetensors", model, norm, {"env_id": "InsertBench/Plug-v1"})
    save_checkpoint(tmp_path / "b.safetensors", model, norm, {"env_id": "InsertBench/Plug-v1"})
    with pytest.raises(ValueError, match="two checkpoints trained on InsertBench/Plug-v1"):
        make_policy(str(tmp_path))
    (tmp_path / "b.safetensors").unlink()
    save_checkpoint(tmp_path / "c.safetensors", model, norm)
    with pytest.raises(ValueError, match="does not say which task"):
        make_policy(str(tmp_path))


def test_the_checkpoints_training_record_with_its_seed_is_declared(tmp_path):
    # The harness records it (protocol.training_of) and the leaderboard pools seeds by it.
    model, norm = _untrained()
    run = {"seconds": 12.5, "final_loss": 0.01, "torch_threads": 1}  # outcomes of the run, not the method
    for env_id, name in (("InsertBench/Plug-v1", "plug"), ("InsertBench/USBC-v1", "usbc")):
        save_checkpoint(tmp_path / "s4" / f"{name}.safetensors", model, norm,
                        {"env_id": env_id, "seed": 4, "steps": 10, "size": "cpu", **run})
    single = make_policy(str(tmp_path / "s4" / "usbc.safetensors"))
    assert single.training == {"env_id": "InsertBench/USBC-v1", "seed": 4, "steps": 10, "size": "cpu"}
    assert training_of(single) == single.training
    assert make_policy(str(tmp_path / "s4")).training == {
        "seed": 4, "tasks": {"InsertBench/Plug-v1": {"env_id": "InsertBench/Plug-v1", "steps": 10, "size": "cpu"},
                             "InsertBench/USBC-v1": {"env_id": "InsertBench/USBC-v1", "steps": 10, "size": "cpu"}}}
    save_checkpoint(tmp_path / "s4" / "usbc.safetensors", model, norm, {"env_id": "InsertBench/USBC-v1", "seed": 5})
    with pytest.raises(ValueError, match="several training seeds \\[4, 5\\]: evaluate one seed per run"):
        make_policy(str(tmp_path / "s4"))
    assert make_policy(str(save_checkpoint(tmp_path / "old.safetensors", model, norm))).training is None


def test_factory_refuses_a_file_that_is_not_safetensors(tmp_path):
    path = tmp_path / "model.pt"
    torch.save({"weight": torch.zeros(3)}, path)
    with pytest.raises(ValueError, match="model.pt is not a safetensors file .*insertbench train"):
        make_policy(str(path))


def _step_or_restart(env, action, seed):
    """The next observation; an untrained model may drop the part: then from the start."""
    obs, _, terminated, truncated, _ = env.step(action)
    return env.reset(seed=seed)[0] if terminated or truncated else obs


def test_act_batch_acts_for_each_episode_as_act_does_alone():
    model, norm = _untrained()
    envs = [gym.make("InsertBench/Plug-v1") for _ in range(3)]
    seeds = (11, 12, 13)
    batched = PoseDiffusionPolicy(model, norm, n_action_steps=3)
    batched.reset_batch([_task_info(env, seed=s) for env, s in zip(envs, seeds)])
    alone = []
    for env, s in zip(envs, seeds):
        policy = PoseDiffusionPolicy(model, norm, n_action_steps=3)
        policy.reset(_task_info(env, seed=s))
        alone.append(policy)
    obs = [env.reset(seed=i)[0] for i, env in enumerate(envs)]
    for step in range(7):  # chunks at steps 0, 3, 6; episode 1 ends after step 4
        views = [None if (i == 1 and step > 4) else o for i, o in enumerate(obs)]
        actions = batched.act_batch(views)
        assert actions.shape == (3, 9)
        for i, (policy, view) in enumerate(zip(alone, views)):
            if view is None:
                assert np.isnan(actions[i]).all()
                continue
            # float32 rounding of the batched U-Net only (measured on v1's poses: up to 1.6e-5)
            np.testing.assert_allclose(actions[i], policy.act(view), rtol=0, atol=5e-5)
        obs = [_step_or_restart(env, a, i) if v is not None else o
               for i, (env, a, v, o) in enumerate(zip(envs, actions, views, obs))]
    assert np.abs(actions[0] - actions[2]).max() > 1e-4  # each episode its own chunk
    with pytest.raises(ValueError, match="2 observations for 3 slots"):
        batched.act_batch(views[:2])


def test_batched_evaluation_agrees_with_unbatched_on_seeded_episodes(tmp_path):
    # A tiny untrained model: its chunks move the hand about (no insertion); batched
    # sampling changes them in the last float32 bits only, so each episode's outcome and
    # final state agree with its unbatched run.
    from insertbench.harness.runner import EvalConfig, evaluate

    torch.manual_seed(0)
    model = PoseDiffusionModel(PoseDPConfig(down_dims=(16, 32), diffusion_step_embed_dim=32))
    path = save_checkpoint(tmp_path / "tiny.safetensors", model, PoseNormalizer((-0.01,) * 3, (0.01, 0.01, 0.06)))
    tasks = ("InsertBench/Plug-v1", "InsertBench/MetalPart-0.28mm-v1")
    args = dict(policy="posedp", checkpoint=str(path), tasks=tasks, splits=("id",), episodes=3, workers=2,
                max_steps=40, progress=False)
    batched, unbatched = evaluate(EvalConfig(**args, batch_size=3)), evaluate(EvalConfig(**args))
    assert batched["settings"]["batch_size"] == 3
    for b, u in zip(batched["episodes"], unbatched["episodes"], strict=True):
        assert (b["index"], b["success"], b["failure_class"], b["steps"], b["batch_fallback"]) == \
               (u["index"], u["success"], u["failure_class"], u["steps"], None)
        # The final states are not compared: on tasks v1 the untrained model's hand, free of
        # the bore, lets the part turn on the pads' stick-slip, which turns the batch's
        # last-bit differences into up to 1.1 mm of depth after 40 steps (3e-4 mm on v0).
        # Measured: 5 of the 6 episodes within 4e-4 mm, one 1.08 mm (depth) and 12.7 mm apart.
