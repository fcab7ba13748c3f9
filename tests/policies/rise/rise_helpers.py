"""Shared by the RISE-like tests (importable by name: a module called ``conftest`` would be
ambiguous): a tiny config, a few thousand times cheaper per sample than ``cpu``, with the
same layers."""

from insertbench.policies.rise.config import RiseConfig

TINY = dict(n_centroids=(64, 16), n_neighbours=8, sa_widths=(32, 64), feature_dim=64, n_heads=4,
            n_encoder_layers=1, feedforward_dim=128, down_dims=(32, 64), diffusion_step_embed_dim=64)


def tiny_config(**overrides) -> RiseConfig:
    return RiseConfig(**{**TINY, **overrides})
