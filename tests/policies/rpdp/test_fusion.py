import torch

from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.fusion import ConcatFusion, GatedFusion
from insertbench.policies.rpdp.model import RPDPModel


def test_gate_lies_in_0_1_and_is_kept_per_row():
    torch.manual_seed(0)
    fusion = GatedFusion(128, 432)
    f_pose = 50 * torch.randn(64, 128)  # large features: a sigmoid still stays inside (0, 1)
    out = fusion(f_pose, torch.randn(64, 432))
    assert out.shape == (64, 128)
    assert fusion.last_gate.shape == (64, 128)
    assert ((fusion.last_gate >= 0) & (fusion.last_gate <= 1)).all()
    fusion(torch.randn(64, 128), torch.randn(64, 432))
    assert ((fusion.last_gate > 0) & (fusion.last_gate < 1)).all()


def test_cat_fusion_projects_to_the_pose_feature_size():
    out = ConcatFusion(128, 432, 128)(torch.randn(5, 128), torch.randn(5, 432))
    assert out.shape == (5, 128)


def test_with_the_gate_closed_rpdp_conditions_the_unet_as_posedp():
    config = RPDPConfig.for_size("cpu", crop_size=32)
    torch.manual_seed(0)
    rpdp = RPDPModel(config).eval()
    posedp = PoseDiffusionModel(config.pose).eval()
    posedp.load_state_dict({k: v for k, v in rpdp.state_dict().items() if k.split(".")[0] in ("encoder", "unet")})
    with torch.no_grad():  # W_g = sigmoid(-1e4) = 0 exactly
        rpdp.fusion.gate[0].weight.zero_()
        rpdp.fusion.gate[0].bias.fill_(-1e4)
    pose = torch.randn(4, 9)
    crops = torch.rand(4, 6, 32, 32), torch.rand(4, 6, 32, 32)
    with torch.no_grad():
        torch.testing.assert_close(rpdp.condition((pose, *crops)), posedp.condition(pose), rtol=0, atol=0)
        noise = torch.randn(4, config.pose.horizon, 9)
        torch.testing.assert_close(rpdp.denoise_from((pose, *crops), noise), posedp.denoise_from(pose, noise))
    assert float(rpdp.mean_gate().max()) == 0.0


def test_rpdp_shares_posedp_modules_and_adds_the_image_branch():
    rpdp = RPDPModel(RPDPConfig.for_size("cpu", crop_size=32))
    posedp_keys = set(PoseDiffusionModel(rpdp.config).state_dict())
    rpdp_keys = set(rpdp.state_dict())
    assert posedp_keys < rpdp_keys
    assert {k.split(".")[0] for k in rpdp_keys - posedp_keys} == {"image_encoder", "fusion"}
