import numpy as np
import pytest
import torch

from insertbench.policies.posedp.checkpoint import save_checkpoint as save_posedp
from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.posedp.normalizer import PoseNormalizer
from insertbench.policies.rpdp.checkpoint import load_checkpoint, save_checkpoint
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.model import RPDPModel
from insertbench.policies.rpdp.rgbd import Frame

K_FULL = np.array([[600.0, 0, 320], [0, 600.0, 240], [0, 0, 1]])
NORMALIZER = PoseNormalizer((-0.01, -0.01, -0.015), (0.01, 0.01, 0.06))


def goal_frame(S):
    rng = np.random.default_rng(0)
    return Frame(rng.integers(0, 256, (S, S, 3), dtype=np.uint8), rng.uniform(0.4, 0.6, (S, S)).astype(np.float32),
                 np.array([[900.0, 0, 16], [0, 900.0, 16], [0, 0, 1]]), np.array([0.0, 0.01, 0.5]))


@pytest.mark.parametrize("fusion", ["prgf", "cat"])
def test_save_load_gives_the_same_model_and_goal(tmp_path, fusion):
    config = RPDPConfig.for_size("cpu", fusion=fusion, crop_size=32)
    torch.manual_seed(0)
    model = RPDPModel(config).eval()
    goal = goal_frame(32)
    path = save_checkpoint(tmp_path / "m.safetensors", model, NORMALIZER, K_FULL, goal, {"env_id": "X"})
    loaded, normalizer, K, goal2, doc = load_checkpoint(path)
    assert loaded.rpdp_config == config and normalizer == NORMALIZER and doc["training"] == {"env_id": "X"}
    np.testing.assert_array_equal(K, K_FULL)
    for a, b in zip((goal.rgb, goal.depth, goal.K_crop, goal.target_c), (goal2.rgb, goal2.depth, goal2.K_crop,
                                                                          goal2.target_c)):
        np.testing.assert_array_equal(a, b)
    obs = (torch.randn(2, 9), torch.rand(2, 6, 32, 32), torch.rand(2, 6, 32, 32))
    noise = torch.randn(2, 20, 9)
    torch.testing.assert_close(model.denoise_from(obs, noise), loaded.denoise_from(obs, noise), rtol=0, atol=0)


def test_a_posedp_checkpoint_is_not_an_rpdp_one(tmp_path):
    path = save_posedp(tmp_path / "p.safetensors", PoseDiffusionModel(RPDPConfig().pose), NORMALIZER)
    with pytest.raises(ValueError, match="insertbench.rpdp/1"):
        load_checkpoint(path)
