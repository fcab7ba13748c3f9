"""The privileged scripted expert solves the loosest and the tightest task through the
arm and the env's action space, and the blind push does not solve a start off the hole
(both run through the harness's episode loop, as ``insertbench eval`` runs them)."""

import gymnasium as gym
import pytest

import insertbench  # noqa: F401
from insertbench.harness.episode import EpisodeJob, run_episode
from insertbench.harness.protocol import is_privileged
from insertbench.harness.reference import blind_push, scripted


def _run(env_id, policy, seed, split):
    env = gym.make(env_id)
    job = EpisodeJob(env_id, split, index=0, seed=seed, policy_seed=0)
    return env, run_episode(env, policy, job, policy.observations, is_privileged(policy))


@pytest.mark.parametrize("env_id", ["InsertBench/Plug-v0", "InsertBench/MetalPart-0.01mm-v0"])
def test_expert_inserts_a_seeded_episode(env_id):
    env, result = _run(env_id, scripted(), seed=0, split="id")
    spec = env.unwrapped.task_spec
    assert result["success"] and result["physics_valid"] and result["failure_class"] is None
    assert result["final_depth_mm"] >= spec.success_depth_fraction * spec.insertion_depth_mm
    # Seated where the hole is: the lateral error is within the clearance.
    assert result["lateral_error_mm"] <= spec.clearance_mm


def test_blind_push_from_a_start_off_the_hole_fails():
    env = gym.make("InsertBench/MetalPart-0.28mm-v0")
    _, info = env.reset(seed=1, options={"split": "train"})
    assert info["lateral_error_mm"] > 5.0  # this seed starts well off the hole axis
    _, result = _run("InsertBench/MetalPart-0.28mm-v0", blind_push(), seed=1, split="train")
    assert not result["success"] and result["failure_class"] in ("miss", "timeout")
