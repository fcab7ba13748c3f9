"""The ACT network: shapes, the ResNet-18 shape of its backbone, the objective."""

import pytest
import torch

from insertbench.policies.act.backbone import ResNet18
from insertbench.policies.act.config import ACTConfig
from insertbench.policies.act.model import ACTModel
from act_helpers import tiny_config


def test_backbone_is_resnet18_shaped():
    """torchvision's resnet18 without its classifier has 11,176,512 parameters (the batch
    norms' affine weights counted; GroupNorm has the same); output stride 32."""
    net = ResNet18()
    assert sum(p.numel() for p in net.parameters()) == 11_176_512
    assert len(net.stages) == 4 and all(len(stage) == 2 for stage in net.stages)
    assert net(torch.zeros(1, 3, 96, 128)).shape == (1, 512, 3, 4)


def test_paper_size_is_acts():
    model = ACTModel(ACTConfig.for_size("paper"))
    n = sum(p.numel() for p in model.parameters())
    assert 80e6 < n < 90e6  # ACT reports about 80 M parameters
    cfg = model.config
    assert (cfg.hidden_dim, cfg.n_heads, cfg.ff_dim, cfg.enc_layers, cfg.dec_layers) == (512, 8, 3200, 4, 7)
    assert (cfg.latent_dim, cfg.chunk_size, cfg.dropout) == (32, 60, 0.1)


def test_forward_shapes_and_inputs_matter():
    torch.manual_seed(0)
    model = ACTModel(tiny_config()).eval()
    frames = torch.randint(0, 256, (3, 2, 96, 128, 3), dtype=torch.uint8)
    proprio = torch.randn(3, 9)
    with torch.inference_mode():
        out = model(model.image_tensor(frames), proprio)
        assert out.shape == (3, 10, 9)
        other_wrist = frames.clone()
        other_wrist[:, 1] = 255 - other_wrist[:, 1]
        assert not torch.allclose(model(model.image_tensor(other_wrist), proprio), out)
        assert not torch.allclose(model(model.image_tensor(frames), proprio + 1.0), out)
    with pytest.raises(ValueError, match="frames must be"):
        model.image_tensor(torch.zeros(1, 2, 48, 64, 3, dtype=torch.uint8))


def test_padded_steps_leave_the_l1_loss_and_kl_is_weighted():
    torch.manual_seed(0)
    model = ACTModel(tiny_config(dropout=0.0)).train()
    images = model.image_tensor(torch.randint(0, 256, (2, 2, 96, 128, 3), dtype=torch.uint8))
    proprio, actions = torch.randn(2, 9), torch.randn(2, 10, 9)
    is_pad = torch.zeros(2, 10, dtype=torch.bool)
    is_pad[:, 6:] = True

    def loss(a, pad, kl_weight):
        return model.loss(images, proprio, a, pad, kl_weight, torch.Generator().manual_seed(1))

    base, parts = loss(actions, is_pad, 10.0)
    assert base.item() == pytest.approx(parts["l1"] + 10.0 * parts["kl"], rel=1e-5) and parts["kl"] > 0
    # The padded targets are not learned from: only the CVAE encoder, which masks them too, sees them.
    changed = actions.clone()
    changed[:, 6:] += 5.0
    assert loss(changed, is_pad, 10.0)[1]["l1"] == pytest.approx(parts["l1"], rel=1e-6)
    assert loss(changed, torch.zeros_like(is_pad), 10.0)[1]["l1"] > parts["l1"] + 1.0
    assert loss(actions, is_pad, 0.0)[0].item() == pytest.approx(parts["l1"], rel=1e-5)


def test_config_round_trip_and_checks():
    cfg = ACTConfig.for_size("cpu", chunk_size=30)
    assert ACTConfig.from_dict(cfg.to_dict()) == cfg
    assert cfg.observations == ("front_rgb", "wrist_rgb", "ee_pose")
    with pytest.raises(ValueError, match="n_action_steps"):
        ACTConfig(chunk_size=5, n_action_steps=6)
    with pytest.raises(ValueError, match="unknown ACTConfig fields"):
        ACTConfig.from_dict({"chunks": 3})
    with pytest.raises(ValueError, match="cameras"):
        ACTConfig(cameras=("side",))
