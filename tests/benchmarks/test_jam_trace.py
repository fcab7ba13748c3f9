"""benchmarks/jam_trace.py: tracing an episode leaves it as the harness runs it (the trace's
record equals an untraced run's), and every step gets a row."""

import sys
from pathlib import Path

import gymnasium as gym
import pytest

from insertbench.harness.episode import TIMING_FIELDS, EpisodeJob, run_episode
from insertbench.harness.protocol import check_policy, is_privileged, obs_mode_for

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from jam_trace import POLICIES, trace  # noqa: E402

ENV = "InsertBench/MetalPart-0.28mm-v1"


def _untraced(policy_name: str, index: int) -> dict:
    policy = POLICIES[policy_name]()
    observations = check_policy(policy)
    env = gym.make(ENV, obs_mode=obs_mode_for(observations), disable_env_checker=True)
    try:
        return run_episode(env, policy, EpisodeJob.of(ENV, "id", index), observations, is_privileged(policy))
    finally:
        env.close()


@pytest.mark.parametrize("policy_name", ["scripted", "pose-servo"])
def test_a_traced_episode_is_the_harness_episode(policy_name):
    rows = []
    record = trace(ENV, 1, "id", policy_name, rows.append)
    untraced = _untraced(policy_name, 1)
    drop = set(TIMING_FIELDS)
    assert {k: v for k, v in record.items() if k not in drop} == {k: v for k, v in untraced.items() if k not in drop}
    steps = [r for r in rows if "step" in r]
    assert [r["step"] for r in steps] == list(range(1, record["steps"] + 1))
    assert rows[-1]["end"] and rows[-1]["final_depth_mm"] == record["final_depth_mm"]
    assert steps[-1]["depth_mm"] == round(record["final_depth_mm"], 4)
