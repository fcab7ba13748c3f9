"""The pose diffusion model: pose encoder + conditional U-Net + DDIM, in normalised units.

Training: noise a demonstrated chunk A^0 to a random step k, predict A^0 back from
(O_t, A^k, k) ("sample" prediction), MSE. Sampling: start from Gaussian noise and take
``num_inference_steps`` DDIM steps (eta = 0, so the only randomness is the start noise).
"""

from __future__ import annotations

import torch
from diffusers import DDIMScheduler
from torch import nn

from insertbench.policies.posedp.config import PoseDPConfig
from insertbench.policies.posedp.encoders import DisentangledPoseEncoder, MLPPoseEncoder
from insertbench.policies.posedp.unet1d import ConditionalUnet1D


def make_scheduler(config: PoseDPConfig) -> DDIMScheduler:
    return DDIMScheduler(num_train_timesteps=config.num_train_timesteps, beta_schedule=config.beta_schedule,
                         prediction_type="sample", clip_sample=True)


def make_encoder(config: PoseDPConfig) -> nn.Module:
    if config.encoder == "disentangled":
        return DisentangledPoseEncoder(config.feature_dim, config.branch_dim, config.encoder_hidden_dim,
                                       config.n_heads, config.encoder_dropout)
    return MLPPoseEncoder(config.feature_dim, config.encoder_hidden_dim)


def pose_of(obs) -> torch.Tensor:
    """The (B, 9) pose of an observation batch: the tensor itself, or the first of a tuple
    (a model with more inputs, ``condition``)."""
    return obs[0] if isinstance(obs, (tuple, list)) else obs


class PoseDiffusionModel(nn.Module):
    """``encoder``: any module from the observation to a (B, ``config.feature_dim``) feature;
    by default the pose encoder ``config.encoder`` names (the RISE-like baseline passes its
    point-cloud encoder, insertbench.policies.rise)."""

    def __init__(self, config: PoseDPConfig, encoder: nn.Module | None = None):
        super().__init__()
        self.config = config
        self.encoder = make_encoder(config) if encoder is None else encoder
        self.unet = ConditionalUnet1D(config.pose_dim, config.feature_dim, config.diffusion_step_embed_dim,
                                      config.down_dims, config.kernel_size, config.n_groups)
        self.scheduler = make_scheduler(config)

    def loss(self, obs: torch.Tensor, chunk: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        """MSE of the denoised chunk. obs (B, 9) (what the encoder takes), chunk (B, h, 9), both normalised."""
        B = chunk.shape[0]
        noise = torch.randn(chunk.shape, generator=generator, dtype=chunk.dtype)
        k = torch.randint(0, self.config.num_train_timesteps, (B,), generator=generator)
        noisy = self.scheduler.add_noise(chunk, noise, k)
        pred = self.unet(noisy, k, self.condition(obs))
        return nn.functional.mse_loss(pred, chunk)

    def condition(self, obs) -> torch.Tensor:
        """The U-Net's observation feature: here F_pose of the (B, 9) pose. The conditioning
        hook: a model that sees more (RPDP's images, insertbench.policies.rpdp) overrides it,
        and everything else (U-Net, diffusion, sampler) stays this class's."""
        return self.encoder(obs)

    @torch.no_grad()
    def sample(self, obs: torch.Tensor, generator: torch.Generator | list[torch.Generator] | None = None,
               num_inference_steps: int | None = None) -> torch.Tensor:
        """(B, 9) normalised observation -> (B, h, 9) normalised chunk. ``generator``: one for
        all the start noise, or a list of B, row b's noise from ``generator[b]`` (a row's noise
        then does not depend on the other rows)."""
        return self.denoise_from(obs, self.start_noise(pose_of(obs).shape[0], generator, pose_of(obs).dtype), num_inference_steps)

    def start_noise(self, batch: int, generator: torch.Generator | list[torch.Generator] | None = None,
                    dtype: torch.dtype = torch.float32) -> torch.Tensor:
        """(batch, h, 9) Gaussian start noise (``generator`` as in ``sample``)."""
        shape = (self.config.horizon, self.config.pose_dim)
        if isinstance(generator, (list, tuple)):
            if len(generator) != batch:
                raise ValueError(f"{len(generator)} generators for a batch of {batch}")
            return torch.stack([torch.randn(shape, generator=g, dtype=dtype) for g in generator])
        return torch.randn((batch, *shape), generator=generator, dtype=dtype)

    @torch.no_grad()
    def denoise_from(self, obs: torch.Tensor, x: torch.Tensor, num_inference_steps: int | None = None) -> torch.Tensor:
        """The deterministic DDIM sampler from start noise ``x`` (B, h, 9) (what the ONNX export
        holds, insertbench.policies.posedp.onnx_sampler)."""
        n = num_inference_steps or self.config.num_inference_steps
        self.scheduler.set_timesteps(n)
        steps, B = self.scheduler.timesteps, x.shape[0]
        # The FiLM of every block for every step at once (row i * B + b: step i, observation b):
        # they do not depend on the trajectory, and batched they cost one pass, not n.
        films = self.unet.films(steps.repeat_interleave(B), self.condition(obs).repeat(n, 1))
        for i, k in enumerate(steps):
            rows = slice(i * B, (i + 1) * B)
            step_films = [(None if scale is None else scale[rows], bias[rows]) for scale, bias in films]
            # eta = 0: the DDIM steps draw no noise (the start noise is all the randomness).
            x = self.scheduler.step(self.unet.denoise(x, step_films), k, x).prev_sample
        return x
