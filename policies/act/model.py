"""The ACT network (Zhao et al., 2023, Fig. 4), top to bottom.

- **Backbone**: every camera's frame through one ResNet-18-shaped network (ACT's code runs
  all cameras through its first backbone), a 1 x 1 projection to the transformer width; the
  cameras' feature maps side by side along the width, with DETR's 2-D sine positions.
- **Encoder**: tokens [style z, proprioception, image features], learned positions for the
  first two.
- **Decoder**: ``chunk_size`` learned queries attend to the encoder's memory; a linear head
  gives the chunk of (normalised) absolute end-effector targets, translation + R6D.
- **CVAE encoder** (training only): a transformer encoder over [CLS, proprioception, the
  demonstrated chunk] with sinusoidal positions; CLS -> (mu, log var) of the style variable
  z (latent 32); at inference z = 0, the prior's mean.

Positions are added to the tokens once at the input (torch's transformer layers), where
DETR's layers add them to the queries and keys of every layer.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn

from insertbench.policies.act.backbone import ResNet18
from insertbench.policies.act.config import POSE_DIM, ACTConfig

# ACT normalises its frames with ImageNet's channel statistics (its backbone's); kept, as a
# fixed scaling of the inputs.
IMAGE_MEAN = (0.485, 0.456, 0.406)
IMAGE_STD = (0.229, 0.224, 0.225)


def sine_positions_1d(n: int, dim: int) -> torch.Tensor:
    """(n, dim) sinusoidal table (Vaswani et al.), as ACT's CVAE encoder uses."""
    pos = torch.arange(n, dtype=torch.float32)[:, None]
    rate = torch.pow(10000.0, -torch.arange(0, dim, 2, dtype=torch.float32) / dim)
    table = torch.zeros(n, dim)
    table[:, 0::2] = torch.sin(pos * rate)
    table[:, 1::2] = torch.cos(pos * rate[: dim // 2])
    return table


def sine_positions_2d(h: int, w: int, dim: int) -> torch.Tensor:
    """(h * w, dim) DETR sine positions (normalised, 2 pi), y features then x features."""
    n_feats = dim // 2
    eps, scale = 1e-6, 2 * math.pi
    y = torch.arange(1, h + 1, dtype=torch.float32)[:, None].expand(h, w) / (h + eps) * scale
    x = torch.arange(1, w + 1, dtype=torch.float32)[None, :].expand(h, w) / (w + eps) * scale
    dim_t = 10000.0 ** (2 * (torch.arange(n_feats) // 2) / n_feats)

    def encode(c: torch.Tensor) -> torch.Tensor:
        p = c[..., None] / dim_t
        return torch.stack([p[..., 0::2].sin(), p[..., 1::2].cos()], dim=-1).flatten(-2)

    return torch.cat([encode(y), encode(x)], dim=-1).reshape(h * w, dim)


def _encoder(config: ACTConfig, layers: int) -> nn.TransformerEncoder:
    layer = nn.TransformerEncoderLayer(config.hidden_dim, config.n_heads, config.ff_dim, config.dropout,
                                       batch_first=True)
    return nn.TransformerEncoder(layer, layers, enable_nested_tensor=False)


class ACTModel(nn.Module):
    def __init__(self, config: ACTConfig):
        super().__init__()
        if config.hidden_dim % 2:
            raise ValueError(f"hidden_dim must be even (sine positions), got {config.hidden_dim}")
        self.config = config
        d, k = config.hidden_dim, config.chunk_size
        self.backbone = ResNet18(config.backbone_widths)
        self.input_proj = nn.Conv2d(self.backbone.out_channels, d, 1)
        self.proprio_proj = nn.Linear(POSE_DIM, d)
        self.latent_out_proj = nn.Linear(config.latent_dim, d)
        self.extra_pos = nn.Embedding(2, d)  # the style and proprioception tokens
        self.encoder = _encoder(config, config.enc_layers)
        dec_layer = nn.TransformerDecoderLayer(d, config.n_heads, config.ff_dim, config.dropout, batch_first=True)
        self.decoder = nn.TransformerDecoder(dec_layer, config.dec_layers)
        self.query_embed = nn.Embedding(k, d)
        self.action_head = nn.Linear(d, POSE_DIM)
        # CVAE encoder
        self.cls_embed = nn.Embedding(1, d)
        self.vae_proprio_proj = nn.Linear(POSE_DIM, d)
        self.vae_action_proj = nn.Linear(POSE_DIM, d)
        self.vae_encoder = _encoder(config, config.vae_enc_layers)
        self.latent_proj = nn.Linear(d, 2 * config.latent_dim)
        self.register_buffer("vae_pos", sine_positions_1d(2 + k, d), persistent=False)
        fh, fw = (math.ceil(s / 32) for s in config.image_hw)
        self.register_buffer("image_pos", sine_positions_2d(fh, fw * len(config.cameras), d), persistent=False)
        self.register_buffer("image_mean", torch.tensor(IMAGE_MEAN).view(1, 1, 3, 1, 1), persistent=False)
        self.register_buffer("image_std", torch.tensor(IMAGE_STD).view(1, 1, 3, 1, 1), persistent=False)

    def image_tensor(self, frames: torch.Tensor) -> torch.Tensor:
        """(B, n_cameras, H, W, 3) uint8 -> (B, n_cameras, 3, H, W) normalised float."""
        expected = (len(self.config.cameras), *self.config.image_hw, 3)
        if tuple(frames.shape[1:]) != expected:
            raise ValueError(f"frames must be (B, {', '.join(map(str, expected))}) uint8, got {tuple(frames.shape)}")
        # Contiguous NCHW: convolving the permuted (channels-last) view corrupted the heap in the
        # backward pass of torch 2.13 on the CPU (double free; seen with the tiny test widths).
        x = frames.permute(0, 1, 4, 2, 3).contiguous().float() / 255.0
        return (x - self.image_mean) / self.image_std

    def encode_style(self, proprio: torch.Tensor, actions: torch.Tensor, is_pad: torch.Tensor):
        """The CVAE encoder: -> (mu, logvar), each (B, latent_dim)."""
        b = proprio.shape[0]
        tokens = torch.cat([self.cls_embed.weight.expand(b, 1, -1), self.vae_proprio_proj(proprio)[:, None],
                            self.vae_action_proj(actions)], dim=1) + self.vae_pos
        mask = torch.cat([torch.zeros(b, 2, dtype=torch.bool, device=is_pad.device), is_pad], dim=1)
        out = self.vae_encoder(tokens, src_key_padding_mask=mask)[:, 0]
        mu, logvar = self.latent_proj(out).chunk(2, dim=-1)
        return mu, logvar

    def decode(self, images: torch.Tensor, proprio: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        """(B, n_cameras, 3, H, W) normalised images, (B, 9) proprioception, (B, latent) z ->
        (B, chunk_size, 9) normalised actions."""
        b, n = images.shape[:2]
        feats = self.input_proj(self.backbone(images.flatten(0, 1)))  # (B n, d, h, w)
        d, h, w = feats.shape[1:]
        # The cameras side by side along the width, as ACT concatenates them.
        feats = feats.view(b, n, d, h, w).permute(0, 3, 1, 4, 2).reshape(b, h * n * w, d)
        tokens = torch.cat([self.latent_out_proj(z)[:, None], self.proprio_proj(proprio)[:, None], feats], dim=1)
        pos = torch.cat([self.extra_pos.weight, self.image_pos], dim=0)
        memory = self.encoder(tokens + pos)
        hs = self.decoder(self.query_embed.weight.expand(b, -1, -1), memory)
        return self.action_head(hs)

    def forward(self, images: torch.Tensor, proprio: torch.Tensor) -> torch.Tensor:
        """Inference: z = 0 (the prior's mean)."""
        z = torch.zeros(proprio.shape[0], self.config.latent_dim, device=proprio.device)
        return self.decode(images, proprio, z)

    def loss(self, images: torch.Tensor, proprio: torch.Tensor, actions: torch.Tensor, is_pad: torch.Tensor,
             kl_weight: float, generator: torch.Generator | None = None) -> tuple[torch.Tensor, dict]:
        """ACT's objective: L1 on the unpadded steps of the chunk + kl_weight * KL(q(z) || N(0, I))."""
        mu, logvar = self.encode_style(proprio, actions, is_pad)
        eps = torch.randn(mu.shape, generator=generator, device=mu.device)
        z = mu + (0.5 * logvar).exp() * eps
        a_hat = self.decode(images, proprio, z)
        l1 = (F.l1_loss(a_hat, actions, reduction="none") * ~is_pad[..., None]).mean()
        kl = (-0.5 * (1 + logvar - mu.pow(2) - logvar.exp())).sum(dim=1).mean()
        return l1 + kl_weight * kl, {"l1": l1.item(), "kl": kl.item()}
