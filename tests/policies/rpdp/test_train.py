import json

import numpy as np
import pytest

from insertbench.cli import main
from insertbench.policies.posedp.config import PoseDPConfig, TrainConfig
from insertbench.policies.posedp.train import train as train_posedp
from insertbench.policies.rpdp import make_cat_policy, make_policy
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.train import train

# The fit: 300 steps on one demonstration at the cpu size, against PoseDP's on the
# same episode with the same training (batch 16 to keep it within minutes on a CPU).
FIT = TrainConfig(steps=300, batch_size=16, lr=1e-3, seed=0)
FIT_FACTOR = 2.0  # RPDP's final loss <= this x PoseDP's (a completed run, seed 0: 0.78)


def test_train_rpdp_writes_a_checkpoint_that_loads_as_the_policy(rgbd_dataset, rgbd_demo, tmp_path):
    out = tmp_path / "rpdp.safetensors"
    assert main(["train", "rpdp", "--dataset", rgbd_dataset, "--steps", "2", "--batch-size", "2", "--no-pretrain",
                 "--out", str(out), "--quiet"]) == 0
    doc = json.loads(out.with_suffix(".json").read_text())
    assert doc["format"] == "insertbench.rpdp/1" and doc["config"]["fusion"] == "prgf"
    assert doc["training"]["crop_size"] == 96 and doc["training"]["env_id"] == "InsertBench/MetalPart-0.03mm-v1"
    assert doc["training"]["pretrained"] is None
    policy = make_policy(str(out))
    assert policy.crop_size == 96 and policy.env_id == "InsertBench/MetalPart-0.03mm-v1"
    # The stored goal is the demonstration's seated last frame.
    np.testing.assert_allclose(policy.stored_goal[0, :3].permute(1, 2, 0).numpy() * 255,
                               rgbd_demo.observations["rgb"][-1], atol=1e-3)
    with pytest.raises(ValueError, match="'prgf' fusion, not 'cat'"):
        make_cat_policy(str(out))


def test_train_rpdp_cat_and_a_missing_pretrained_encoder(rgbd_dataset, tmp_path):
    out = tmp_path / "cat.safetensors"
    assert main(["train", "rpdp-cat", "--dataset", rgbd_dataset, "--steps", "1", "--batch-size", "2",
                 "--no-pretrain", "--out", str(out), "--quiet"]) == 0
    assert make_cat_policy(str(out)).model.rpdp_config.fusion == "cat"
    with pytest.raises(SystemExit, match="pretrain rgbd-encoder"):
        main(["train", "rpdp", "--dataset", rgbd_dataset, "--pretrained", str(tmp_path / "none.safetensors")])


@pytest.mark.slow
def test_300_steps_fit_one_demo_within_a_factor_of_posedp(rgbd_demo, expert_demo, K_full):
    rpdp, _ = train([rgbd_demo], RPDPConfig.for_size("cpu"), FIT, K_full, progress=False)
    posedp = train_posedp([expert_demo], PoseDPConfig.for_size("cpu"), FIT, progress=False)
    rpdp_loss, posedp_loss = rpdp.losses[-50:].mean(), posedp.losses[-50:].mean()
    print(f"final loss: RPDP {rpdp_loss:.5f}, PoseDP {posedp_loss:.5f}, ratio {rpdp_loss / posedp_loss:.2f}; "
          f"first: {rpdp.losses[:20].mean():.4f}, {posedp.losses[:20].mean():.4f}")
    assert rpdp_loss < 0.2 * rpdp.losses[:20].mean()  # it learns
    assert rpdp_loss <= FIT_FACTOR * posedp_loss
