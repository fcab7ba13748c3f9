"""One demonstration for the policy tests, recorded once per session: the plain scripted
expert (no human-like variability) on the train split with ``pose_noise="none"``. The
tests check that the network, the sampler and the executor reproduce a demonstration,
which the estimator's noise in the labels would blur by design."""

import dataclasses

import pytest
import torch

from insertbench.demos import DemoConfig, generate_demos
from policy_test_data import dataset_folder

DEMO_CONFIG = DemoConfig("InsertBench/MetalPart-0.03mm-v1", n=1, seed=0, pose_noise="none", human_like=None)
CLOUD_DEMO_CONFIG = dataclasses.replace(DEMO_CONFIG, obs_mode="pose+pointcloud")


@pytest.fixture(scope="session")
def expert_demo():
    (demo,) = generate_demos(DEMO_CONFIG).demos
    return demo


@pytest.fixture(scope="session")
def demo_dataset(expert_demo, tmp_path_factory):
    """``expert_demo`` saved as a Minari dataset in a temporary folder; the dataset's folder
    (what ``--dataset`` takes besides an id, without MINARI_DATASETS_PATH set)."""
    return dataset_folder(DEMO_CONFIG, expert_demo, tmp_path_factory)


@pytest.fixture(scope="session")
def cloud_demo():
    """The same demonstration recorded with the point cloud (the RISE-like baseline's input)."""
    (demo,) = generate_demos(CLOUD_DEMO_CONFIG).demos
    return demo


@pytest.fixture(scope="session")
def cloud_dataset(cloud_demo, tmp_path_factory):
    return dataset_folder(CLOUD_DEMO_CONFIG, cloud_demo, tmp_path_factory)


@pytest.fixture
def deterministic_torch():
    """One thread and torch's deterministic algorithms, for the bit-identical training tests."""
    threads, was = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    yield
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(was)
