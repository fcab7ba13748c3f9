"""One episode in-process: what the policy sees, and its mistakes recorded as policy_error;
a batch of episodes in lock-step, each recorded as if it had run alone."""

import gymnasium as gym
import numpy as np
import pytest

import insertbench  # noqa: F401
from harness_test_policies import BatchedJitter, Misbehaving, Recorder
from insertbench.harness.episode import (TIMING_FIELDS, BatchError, EpisodeJob, PolicyError, check_action, run_batch,
                                         run_episode)

ENV_ID = "InsertBench/MetalPart-0.28mm-v1"
JOB = EpisodeJob(ENV_ID, "id", index=0, seed=1_000_000, policy_seed=12345)


@pytest.fixture(scope="module")
def env():
    env = gym.make(ENV_ID, disable_env_checker=True)
    yield env
    env.close()


def test_a_policy_sees_only_what_it_declares_and_its_own_seed(env):
    policy = Recorder(observations=("ee_pose", "rel_pose"))
    rec = run_episode(env, policy, JOB, policy.observations, privileged=False, max_steps=3)
    assert all(set(obs) == {"ee_pose", "rel_pose"} for obs in policy.seen)
    (info,) = policy.task_infos
    assert (info.env_id, info.split, info.seed, info.obs_mode, info.control_hz) == (ENV_ID, "id", 12345, "pose", 30.0)
    assert info.action_space.shape == (9,) and info.goal == {}
    assert rec["steps"] == 3 and rec["failure_class"] == "timeout" and "max_steps=3" in rec["failure_message"]
    assert rec["seed"] == 1_000_000 and rec["policy_seed"] == 12345 and not rec["success"]


def test_a_privileged_policy_gets_the_true_info(env):
    policy = Recorder(observations=("ee_pose",), privileged=True)
    run_episode(env, policy, JOB, policy.observations, privileged=True, max_steps=2)
    obs = policy.seen[0]
    assert set(obs) == {"ee_pose", "info"} and obs["info"]["T_base_source"].shape == (4, 4)


@pytest.mark.parametrize("mode,message", [("raise", "act() raised RuntimeError: deliberate failure"),
                                          ("nan", "NaN or inf"), ("shape", "shape (7,), expected (9,)"),
                                          ("raise_in_reset", "reset() raised KeyError")])
def test_policy_mistakes_end_the_episode_as_policy_error(env, mode, message):
    policy = Misbehaving(plan={"MetalPart-0.28mm-v1": mode}, at_step=3)
    rec = run_episode(env, policy, JOB, policy.observations, privileged=False, max_steps=10)
    assert rec["failure_class"] == "policy_error" and not rec["success"]
    assert message in rec["failure_message"]
    assert rec["steps"] == (0 if mode == "raise_in_reset" else 2)  # the steps before the mistake
    assert rec["final_depth_mm"] is not None  # the state at the mistake is recorded


@pytest.mark.parametrize("action,match", [(None, "returned None"), ([1, 2], "shape"),
                                          (np.full(9, np.inf), "NaN or inf"), (np.zeros(9), "not a pose"),
                                          ("abc", "not numeric")])
def test_bad_actions_are_described(action, match):
    with pytest.raises(PolicyError, match=match):
        check_action(action, (9,))


def test_a_good_action_passes_unchanged():
    a = np.array([0.3, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0])
    np.testing.assert_array_equal(check_action(a.tolist(), (9,)), a)


class _FinishesAfter:
    """Holds the first observed ee pose and says it is finished after ``n`` actions."""

    observations = ("ee_pose",)

    def __init__(self, n):
        self.n = n

    def reset(self, task_info):
        self.count = 0

    def act(self, obs):
        self.count += 1
        return obs["ee_pose"]

    def finished(self):
        return self.count >= self.n


def test_a_policy_can_end_its_episode_as_a_classified_failure(env):
    rec = run_episode(env, _FinishesAfter(4), JOB, ("ee_pose",), privileged=False, max_steps=50)
    assert rec["steps"] == 4 and not rec["success"]
    # Held at the start, far above the fixture: neither in the hole nor over it.
    assert rec["failure_class"] in ("miss", "timeout") and rec["failure_class"] == env.unwrapped.failure_class_now()
    assert rec["failure_message"] == f"ended by the policy at {rec['sim_time_s']:.2f} s"


def _untimed(rec):
    return {k: v for k, v in rec.items() if k not in TIMING_FIELDS}


BATCH = [EpisodeJob(ENV_ID, "id", index=i, seed=1_000_000 + i, policy_seed=100 + i) for i in range(3)]


@pytest.mark.parametrize("physics_threads", [1, 2, 3])
def test_a_batch_records_each_episode_as_it_runs_alone(physics_threads):
    envs = [gym.make(ENV_ID, disable_env_checker=True) for _ in BATCH]
    done = []
    run_batch(envs, BatchedJitter(end_after=3), BATCH, ("ee_pose",), privileged=False, on_done=done.append,
              max_steps=4, physics_threads=physics_threads)
    alone = [run_episode(envs[0], BatchedJitter(end_after=3), job, ("ee_pose",), privileged=False, max_steps=4)
             for job in BATCH]
    # Policy seeds 100, 101, 102 (end_after + seed % 3 = 4, 5, 3 steps): the third episode
    # ends first, after 3 steps; the first is finished after 4; max_steps stops the second.
    assert [e["index"] for e in done] == [2, 0, 1]  # reported as they end
    done = sorted(done, key=lambda e: e["index"])
    assert [e["steps"] for e in done] == [4, 4, 3]
    assert [e["failure_message"][:8] for e in done] == ["ended by", "stopped ", "ended by"]
    assert [_untimed(e) for e in done] == [_untimed(e) for e in alone]
    assert len({e["final_depth_mm"] for e in done}) == 3


def test_a_batch_keeps_the_envs_time_limit_and_refuses_wrappers_it_would_bypass():
    envs = [gym.make(ENV_ID, disable_env_checker=True, max_episode_steps=3) for _ in BATCH]
    done = []
    run_batch(envs, BatchedJitter(), BATCH, ("ee_pose",), privileged=False, on_done=done.append, physics_threads=2)
    alone = [run_episode(envs[0], BatchedJitter(), job, ("ee_pose",), privileged=False) for job in BATCH]
    assert [e["steps"] for e in done] == [3, 3, 3]  # truncated by the TimeLimit, as alone
    assert [_untimed(e) for e in done] == [_untimed(e) for e in alone]
    wrapped = [gym.wrappers.ClipAction(gym.make(ENV_ID, disable_env_checker=True)) for _ in BATCH]
    with pytest.raises(ValueError, match="cannot apply the wrapper ClipAction"):
        run_batch(wrapped, BatchedJitter(), BATCH, ("ee_pose",), privileged=False, on_done=done.append)


def test_a_failing_batched_call_names_the_episodes_left_to_rerun():
    envs = [gym.make(ENV_ID, disable_env_checker=True) for _ in BATCH]
    done = []
    with pytest.raises(BatchError, match="act_batch\\(\\) raised RuntimeError: deliberate batch failure") as err:
        run_batch(envs, BatchedJitter(fail="raise", fail_at=2, end_after=1), BATCH, ("ee_pose",), privileged=False,
                  on_done=done.append)
    # end_after=1: the episode of seed 102 ends after its first step, before the failing second call.
    assert [e["index"] for e in done] == [2] and [job.index for job in err.value.jobs] == [0, 1]


def test_the_record_carries_the_episode_s_wall_penetration_and_in_hand_slip(env):
    """The results file's per-episode figures are the env's at the episode's last step."""
    policy = Recorder(observations=("ee_pose",))
    rec = run_episode(env, policy, JOB, policy.observations, privileged=False, max_steps=4)
    _, info = env.unwrapped.observe()
    for key in ("max_penetration_um", "max_wall_penetration_um", "grasp_slip_mm", "grasp_slip_deg"):
        assert rec[key] == info[key], key
    assert rec["grasp_slip_mm"] > 0.0  # the held part moves in the grasp a little (micrometres) as the arm holds
