"""One demonstration recorded with the point cloud (the plain scripted expert, train
split, ``pose_noise="none"``), once per session, as tests/policies/conftest.py records
PoseDP's."""

import pytest
import torch

from insertbench.demos import DemoConfig, generate_demos

CLOUD_DEMO_CONFIG = DemoConfig("InsertBench/MetalPart-0.03mm-v1", n=1, seed=0, obs_mode="pose+pointcloud",
                               pose_noise="none", human_like=None)

@pytest.fixture(scope="session")
def cloud_demo():
    (demo,) = generate_demos(CLOUD_DEMO_CONFIG).demos
    return demo


@pytest.fixture(scope="session")
def cloud_dataset(cloud_demo, tmp_path_factory):
    """``cloud_demo`` saved as a Minari dataset; its folder (what ``--dataset`` takes)."""
    import minari

    from insertbench.demos import Generated, save_dataset

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MINARI_DATASETS_PATH", str(tmp_path_factory.mktemp("minari")))
        ds_id = save_dataset(Generated(CLOUD_DEMO_CONFIG, [cloud_demo])).id
        return str(minari.storage.get_dataset_path(ds_id))


@pytest.fixture(autouse=True)
def one_torch_thread():
    """One torch thread, as ``insertbench train`` defaults to: on a shared, oversubscribed
    machine two threads were measured 20x slower per sample than one."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
