import pytest
import torch
from torch import nn

from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.image_encoder import GoalConditionedRGBDEncoder
from insertbench.policies.rpdp.rgbd import CHANNELS


def test_f_img_sizes_are_the_documented_ones():
    assert RPDPConfig.for_size("paper").image_dim == 1200  # the paper's f_img, 320 px crops
    assert RPDPConfig.for_size("paper").crop_size == 320
    cpu = RPDPConfig.for_size("cpu")
    assert (cpu.crop_size, cpu.n_tokens, cpu.image_dim) == (96, 144, 432)
    with pytest.raises(ValueError, match="multiple of 8"):
        RPDPConfig.for_size("cpu", crop_size=100)


def test_encoder_maps_a_crop_pair_to_f_img():
    config = RPDPConfig.for_size("cpu", crop_size=32)
    encoder = GoalConditionedRGBDEncoder(config).eval()
    f = encoder(torch.rand(3, CHANNELS, 32, 32), torch.rand(3, CHANNELS, 32, 32))
    assert f.shape == (3, config.image_dim) and torch.isfinite(f).all()
    with pytest.raises(ValueError, match="tokens"):
        encoder(torch.rand(1, CHANNELS, 48, 48), torch.rand(1, CHANNELS, 48, 48))


def test_the_stem_is_one_parameter_set_applied_to_both_crops():
    config = RPDPConfig.for_size("cpu", crop_size=32)
    torch.manual_seed(0)
    encoder = GoalConditionedRGBDEncoder(config).eval()
    image_convs = [m for m in encoder.modules() if isinstance(m, nn.Conv2d) and m.in_channels == CHANNELS]
    assert len(image_convs) == 1  # one first convolution: no second stem for the goal
    seen = {}
    encoder.joint.register_forward_pre_hook(lambda module, inputs: seen.update(joint_in=inputs[0]))
    current, goal = torch.rand(2, CHANNELS, 32, 32), torch.rand(2, CHANNELS, 32, 32)
    with torch.no_grad():
        encoder(current, goal)
        c2 = config.stem_dims[1]
        torch.testing.assert_close(seen["joint_in"][:, :c2], encoder.stem(current))
        torch.testing.assert_close(seen["joint_in"][:, c2:], encoder.stem(goal))
    # And the goal changes the feature (the encoder is goal-conditioned).
    with torch.no_grad():
        assert not torch.allclose(encoder(current, goal), encoder(current, current))
