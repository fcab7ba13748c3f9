"""ACT as a harness policy: temporal ensembling, save / load, the task check, the entry point,
an episode in the env."""

import gymnasium as gym
import numpy as np
import pytest
import torch

import insertbench  # noqa: F401
from act_helpers import tiny_config
from insertbench import se3
from insertbench.harness.loading import load_factory, resolve
from insertbench.harness.protocol import TaskInfo, check_policy, obs_mode_for
from insertbench.policies.act.checkpoint import load_act_checkpoint, save_act_checkpoint
from insertbench.policies.act.data import MeanStd
from insertbench.policies.act.model import ACTModel
from insertbench.policies.act.policy import ACTPolicy, make_policy
from insertbench.policies.act.train import ACTNormalizers

DOWN = np.array([1.0, 0, 0, 0, -1, 0])  # R6D of a gripper pointing down


def normalizers() -> ACTNormalizers:
    return ACTNormalizers(MeanStd(np.r_[0.3, 0, 0.1, DOWN], np.full(9, 0.01)),
                          MeanStd(np.r_[0.3, 0, 0.1, DOWN], np.full(9, 0.01)))


def task_info(env_id="InsertBench/MetalPart-0.03mm-v1", seed=0) -> TaskInfo:
    return TaskInfo(env_id=env_id, split="id", control_hz=30.0, obs_mode="images", action_space=None, seed=seed)


def observation(rng) -> dict:
    return {"front_rgb": rng.integers(0, 256, (96, 128, 3), dtype=np.uint8),
            "wrist_rgb": rng.integers(0, 256, (96, 128, 3), dtype=np.uint8), "ee_pose": np.r_[0.3, 0, 0.1, DOWN]}


class _KnownChunks(ACTPolicy):
    """The chunk predicted at step t moves x by t mm at every step of it: the ensemble at t
    is then the weighted mean of the steps t0 of the chunks covering t."""

    def predict_chunks(self, observations):
        t0 = np.array([self.slots[i].t for i in range(len(self.slots))])[:len(observations)]
        chunk = np.tile(np.r_[0.3, 0, 0.1, DOWN], (len(observations), self.config.chunk_size, 1))
        chunk[:, :, 0] += t0[:, None] * 1e-3
        return chunk


def test_temporal_ensemble_weights_the_oldest_chunk_most():
    cfg = tiny_config(chunk_size=4, ensemble_m=0.5)
    policy = _KnownChunks(ACTModel(cfg), normalizers())
    policy.reset(task_info())
    rng = np.random.default_rng(0)
    for t in range(8):
        action = policy.act(observation(rng))
        t0 = np.arange(max(0, t - 3), t + 1)  # the chunks covering t, oldest first
        w = np.exp(-0.5 * np.arange(len(t0)))
        assert action[0] == pytest.approx(0.3 + (w @ t0) / w.sum() * 1e-3, abs=1e-12), t
        assert np.allclose(action[3:], DOWN)
    assert len(policy.slots[0].chunks) <= 4


def test_without_ensembling_a_chunk_runs_n_action_steps():
    policy = _KnownChunks(ACTModel(tiny_config(chunk_size=4)), normalizers(), temporal_ensemble=False,
                          n_action_steps=3)
    policy.reset(task_info())
    rng = np.random.default_rng(0)
    xs = [policy.act(observation(rng))[0] for _ in range(7)]
    assert np.allclose(np.array(xs) - 0.3, np.array([0, 0, 0, 3, 3, 3, 6]) * 1e-3)


def test_actions_are_poses_and_deterministic():
    torch.manual_seed(0)
    policy = ACTPolicy(ACTModel(tiny_config()), normalizers())
    obs = [observation(np.random.default_rng(s)) for s in range(3)]
    runs = []
    for _ in range(2):
        policy.reset(task_info())
        runs.append(np.stack([policy.act(o) for o in obs]))
    assert np.array_equal(runs[0], runs[1])
    R = se3.pose9_to_pose(runs[0])[:, :3, :3]
    assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=1e-12)


def test_batched_slots_act_as_single_episodes():
    torch.manual_seed(0)
    policy = ACTPolicy(ACTModel(tiny_config()), normalizers())
    obs = [[observation(np.random.default_rng(10 * slot + t)) for t in range(3)] for slot in range(2)]
    singles = []
    for slot in range(2):
        policy.reset(task_info(seed=slot))
        singles.append(np.stack([policy.act(o) for o in obs[slot]]))
    policy.reset_batch([task_info(seed=0), task_info(seed=1)])
    batched = [policy.act_batch([obs[0][t], obs[1][t]]) for t in range(3)]
    assert np.allclose(np.stack(batched, axis=1), np.stack(singles), atol=1e-6)
    assert policy.act_batch([None, obs[1][0]])[0].tolist() == [0.0] * 9  # an ended slot's row is ignored


def test_save_load_gives_the_same_actions_and_refuses_another_task(tmp_path):
    torch.manual_seed(0)
    model = ACTModel(tiny_config())
    path = save_act_checkpoint(tmp_path / "act.safetensors", model, normalizers(),
                               {"env_id": "InsertBench/MetalPart-0.03mm-v1"})
    loaded, norms, doc = load_act_checkpoint(path)
    assert loaded.config == model.config and path.with_suffix(".json").exists()
    assert all(torch.equal(a, b) for a, b in zip(model.state_dict().values(), loaded.state_dict().values()))
    policy, direct = make_policy(str(path)), ACTPolicy(model, normalizers())
    obs = observation(np.random.default_rng(0))
    policy.reset(task_info())
    direct.reset(task_info())
    assert np.array_equal(policy.act(obs), direct.act(obs))
    with pytest.raises(ValueError, match="trained on InsertBench/MetalPart-0.03mm-v1, not InsertBench/USBC-v1"):
        policy.reset(task_info("InsertBench/USBC-v1"))
    # A folder: one checkpoint per task.
    folder = make_policy(str(tmp_path))
    with pytest.raises(ValueError, match="no checkpoint trained on InsertBench/USBC-v1"):
        folder.reset(task_info("InsertBench/USBC-v1"))
    with pytest.raises(ValueError, match="needs a trained checkpoint"):
        make_policy(None)


def test_a_posedp_checkpoint_is_refused(tmp_path):
    from insertbench.policies.posedp.checkpoint import save_checkpoint
    from insertbench.policies.posedp.config import PoseDPConfig
    from insertbench.policies.posedp.model import PoseDiffusionModel
    from insertbench.policies.posedp.normalizer import PoseNormalizer

    path = save_checkpoint(tmp_path / "p.safetensors", PoseDiffusionModel(PoseDPConfig()),
                           PoseNormalizer((-0.01,) * 3, (0.01, 0.01, 0.06)))
    with pytest.raises(ValueError, match="expected 'insertbench.act/1'"):
        make_policy(str(path))


def test_the_harness_finds_act_and_gives_it_the_images_mode():
    ref = resolve("act")
    assert ref.target == "insertbench.policies.act.policy:make_policy"
    assert load_factory(ref.target) is make_policy
    policy = ACTPolicy(ACTModel(tiny_config()), normalizers())
    assert obs_mode_for(check_policy(policy)) == "images"


def test_acts_in_the_env_on_its_frames():
    env = gym.make("InsertBench/MetalPart-0.03mm-v1", obs_mode="images").unwrapped
    try:
        obs, _ = env.reset(seed=0)
    except Exception as exc:  # no offscreen GL here
        pytest.skip(f"offscreen rendering unavailable ({exc})")
    torch.manual_seed(0)
    policy = ACTPolicy(ACTModel(tiny_config()), normalizers())
    policy.reset(task_info())
    for _ in range(3):
        action = policy.act({k: obs[k] for k in policy.observations})
        assert env.action_space.shape == action.shape
        obs, *_ = env.step(action)
