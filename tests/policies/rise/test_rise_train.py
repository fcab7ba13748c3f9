import json

import numpy as np
import pytest
import torch

from insertbench.cli import main
from insertbench.policies.posedp.config import TrainConfig
from insertbench.policies.rise import make_policy
from insertbench.policies.rise.checkpoint import read_document, save_checkpoint
from insertbench.policies.rise.data import action_chunks
from insertbench.policies.rise.model import RiseModel
from insertbench.policies.rise.policy import RisePolicy
from insertbench.policies.rise.train import train
from rise_helpers import tiny_config

# 40 steps at batch 8 on the one demo (measured: loss 0.111 -> 0.025 over the first and
# last 20 steps; chunk error 8.2 mm, an untrained model's 26.5 mm).
QUICK = TrainConfig(steps=40, batch_size=8, lr=2e-3, seed=0)
QUICK_MAX_MM, UNTRAINED_MIN_MM = 15.0, 20.0


def chunk_error_mm(policy: RisePolicy, demo, every: int = 5) -> float:
    """Mean distance (mm) of the predicted end-effector targets from the demonstrated ones,
    over every ``every``-th step of the demo and every pose of the chunk."""
    policy.generator.manual_seed(0)
    pred = policy.predict_actions(demo.observations["pointcloud"][:-1:every])
    labels = action_chunks(demo.actions, policy.model.config.horizon)[::every]
    return float(np.linalg.norm(pred[..., :3] - labels[..., :3], axis=-1).mean() * 1e3)


@pytest.fixture(scope="module")
def quick(cloud_demo):
    return train([cloud_demo], tiny_config(), QUICK, progress=False)


@pytest.fixture
def deterministic_torch():
    was = torch.are_deterministic_algorithms_enabled()
    torch.use_deterministic_algorithms(True)  # on the one thread of conftest.one_torch_thread
    yield
    torch.use_deterministic_algorithms(was)


def test_a_short_fit_on_one_demo_lowers_the_loss_and_the_chunk_error(quick, cloud_demo):
    assert quick.losses[-20:].mean() < 0.5 * quick.losses[:20].mean()
    torch.manual_seed(0)
    untrained = RisePolicy(RiseModel(quick.model.config).eval(), quick.normalizer)
    trained_mm, untrained_mm = chunk_error_mm(RisePolicy(quick.model, quick.normalizer), cloud_demo), \
        chunk_error_mm(untrained, cloud_demo)
    assert trained_mm < QUICK_MAX_MM and untrained_mm > UNTRAINED_MIN_MM, (trained_mm, untrained_mm)


def test_seeded_training_is_bit_identical(cloud_demo, deterministic_torch):
    few = TrainConfig(steps=2, batch_size=4, seed=0)
    a = train([cloud_demo], tiny_config(), few, progress=False).model.state_dict()
    b = train([cloud_demo], tiny_config(), few, progress=False).model.state_dict()
    c = train([cloud_demo], tiny_config(), TrainConfig(steps=2, batch_size=4, seed=1), progress=False)
    assert all(torch.equal(a[k], b[k]) for k in a)
    assert not all(torch.equal(a[k], v) for k, v in c.model.state_dict().items())


def test_save_load_gives_identical_predictions(quick, cloud_demo, tmp_path):
    training = {"steps": QUICK.steps, "env_id": "InsertBench/MetalPart-0.03mm-v1"}
    path = save_checkpoint(tmp_path / "rise.safetensors", quick.model, quick.normalizer, training)
    loaded = make_policy(str(path))
    original = RisePolicy(quick.model, quick.normalizer)
    clouds = cloud_demo.observations["pointcloud"][::50]
    for seed in (0, 7):
        original.generator.manual_seed(seed)
        loaded.generator.manual_seed(seed)
        np.testing.assert_array_equal(loaded.predict_actions(clouds), original.predict_actions(clouds))
    doc = read_document(path)
    assert loaded.normalizer == quick.normalizer and loaded.env_id == training["env_id"]
    assert json.loads(path.with_suffix(".json").read_text()) == doc and doc["format"] == "insertbench.rise/1"


def test_train_rise_writes_a_checkpoint_the_factory_loads(cloud_dataset, cloud_demo, tmp_path):
    out = tmp_path / "rise.safetensors"
    assert main(["train", "rise", "--dataset", cloud_dataset, "--steps", "1", "--batch-size", "2",
                 "--n-action-steps", "5", "--out", str(out), "--quiet"]) == 0
    training = read_document(out)["training"]
    assert (training["policy"], training["n_samples"], training["size"]) == ("rise", cloud_demo.n_steps, "cpu")
    assert training["env_id"] == "InsertBench/MetalPart-0.03mm-v1"
    policy = make_policy(str(out))
    assert policy.n_action_steps == 5 and policy.model.config.n_centroids == (256, 64)


def test_train_rise_refuses_a_dataset_without_clouds(demo_dataset, tmp_path):
    with pytest.raises(SystemExit, match="--obs pose\\+pointcloud"):
        main(["train", "rise", "--dataset", demo_dataset, "--steps", "1", "--out", str(tmp_path / "r.safetensors"),
              "--quiet"])
