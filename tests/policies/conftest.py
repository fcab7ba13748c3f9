"""One demonstration for the policy tests, recorded once per session: the plain scripted
expert (no human-like variability) on the train split with ``pose_noise="none"``. The
tests check that the network, the sampler and the executor reproduce a demonstration,
which the estimator's noise in the labels would blur by design."""

import pytest

from insertbench.demos import DemoConfig, generate_demos

DEMO_CONFIG = DemoConfig("InsertBench/MetalPart-0.03mm-v0", n=1, seed=0, pose_noise="none", human_like=None)


@pytest.fixture(scope="session")
def expert_demo():
    (demo,) = generate_demos(DEMO_CONFIG).demos
    return demo
