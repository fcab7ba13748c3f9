"""A demonstration recorded with ``obs_mode="images"`` for the ACT tests where the fit
matters (act_helpers has the synthetic ones, where only shapes and bookkeeping do)."""

import pytest

from insertbench.demos import DemoConfig, generate_demos
from policy_test_data import dataset_folder

IMAGES_DEMO_CONFIG = DemoConfig("InsertBench/MetalPart-0.03mm-v1", n=1, seed=0, pose_noise="none", human_like=None,
                                obs_mode="images")


@pytest.fixture(scope="session")
def images_demo():
    (demo,) = generate_demos(IMAGES_DEMO_CONFIG).demos
    return demo


@pytest.fixture(scope="session")
def images_dataset(images_demo, tmp_path_factory):
    """``images_demo`` as a Minari dataset; the dataset's folder."""
    return dataset_folder(IMAGES_DEMO_CONFIG, images_demo, tmp_path_factory)
