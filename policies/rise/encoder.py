"""The point-cloud encoder: PointNet++-style set abstraction, then a transformer over the
point tokens read out by one learned query, -> the feature that conditions the U-Net.

RISE (Wang et al., 2024) encodes the cloud with a sparse 3-D convolutional network
(MinkowskiEngine), which cannot be installed here; this uses set abstraction (Qi et al.,
2017) instead: the env's cloud is a fixed set of 1024 points cropped around the two
objects, whose extent changes from episode to episode, and set abstraction costs what
the points cost (a dense voxel grid costs its whole volume, mostly empty, which is what
sparse convolution avoids). Each level picks centroids, groups each centroid's k nearest
points (their offsets from it and their features) and max-pools a shared MLP over them.
The first level takes every (N / M)-th point of the cloud as its centroids: the env's
points are a uniform random draw from the visible depth pixels, in random order
(insertbench.perception.crop.point_cloud), so this is a uniform sample of the surface, and
a cloud in raster order would still be spread over the image; farthest-point sampling
there cost about 40 % of a training step (measured, batch 16). Deeper levels use
farthest-point sampling (PointNet++'s) over the fewer centroids. LayerNorm, not PointNet++'s BatchNorm: a row's feature
never depends on the other rows of its batch (the harness's batched protocol).
"""

from __future__ import annotations

import torch
from torch import nn

from insertbench.policies.rise.config import RiseConfig


@torch.no_grad()
def farthest_point_indices(points: torch.Tensor, n: int) -> torch.Tensor:
    """(B, N, 3) -> (B, n) indices of farthest-point samples, the first being point 0 (the
    env's points come in random order: a random start, fixed by the observation)."""
    B, N, _ = points.shape
    chosen = torch.zeros(B, n, dtype=torch.long)
    nearest = torch.full((B, N), float("inf"), dtype=points.dtype)
    last = torch.zeros(B, dtype=torch.long)
    rows = torch.arange(B)
    for i in range(1, n):
        d = ((points - points[rows, last][:, None]) ** 2).sum(-1)
        nearest = torch.minimum(nearest, d)
        last = nearest.argmax(-1)
        chosen[:, i] = last
    return chosen


def gather(x: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """x (B, N, C), idx (B, ...) -> (B, ..., C)."""
    B = x.shape[0]
    flat = idx.reshape(B, -1)
    return x[torch.arange(B)[:, None], flat].reshape(*idx.shape, x.shape[-1])


def point_mlp(in_dim: int, out_dim: int) -> nn.Sequential:
    hidden = out_dim // 2
    return nn.Sequential(nn.Linear(in_dim, hidden), nn.LayerNorm(hidden), nn.GELU(),
                         nn.Linear(hidden, out_dim), nn.LayerNorm(out_dim), nn.GELU())


class SetAbstraction(nn.Module):
    """One level: (B, N, 3) points with (B, N, C) features -> (B, M, 3) centroids, (B, M, C')."""

    def __init__(self, n_centroids: int, n_neighbours: int, in_dim: int, out_dim: int, strided: bool = False):
        super().__init__()
        self.n_centroids, self.n_neighbours, self.strided = n_centroids, n_neighbours, strided
        self.mlp = point_mlp(3 + in_dim, out_dim)

    def centroid_indices(self, points: torch.Tensor) -> torch.Tensor:
        """(B, N, 3) -> (B, M): every (N / M)-th point if ``strided``, else farthest-point samples."""
        if not self.strided:
            return farthest_point_indices(points, self.n_centroids)
        B, N, _ = points.shape
        return (torch.arange(self.n_centroids) * N // self.n_centroids).expand(B, -1)

    def forward(self, points: torch.Tensor, features: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
        centroids = gather(points, self.centroid_indices(points))
        k = min(self.n_neighbours, points.shape[1])
        neighbours = torch.cdist(centroids, points).topk(k, dim=-1, largest=False).indices  # (B, M, k)
        grouped = gather(points, neighbours) - centroids[:, :, None]  # offsets from the centroid
        if features is not None:
            grouped = torch.cat([grouped, gather(features, neighbours)], dim=-1)
        return centroids, self.mlp(grouped).amax(dim=2)


class PointCloudEncoder(nn.Module):
    def __init__(self, config: RiseConfig):
        super().__init__()
        widths = (0, *config.sa_widths)
        self.levels = nn.ModuleList([SetAbstraction(m, config.n_neighbours, c_in, c_out, strided=i == 0)
                                     for i, (m, c_in, c_out) in enumerate(zip(config.n_centroids, widths[:-1],
                                                                             widths[1:]))])
        d = config.feature_dim
        self.token_projection = nn.Linear(widths[-1], d)
        # Where each token is: a learned embedding of its centroid (RISE: sinusoidal, of the voxel).
        self.position_embedding = nn.Sequential(nn.Linear(3, d), nn.GELU(), nn.Linear(d, d))
        layer = dict(d_model=d, nhead=config.n_heads, dim_feedforward=config.feedforward_dim,
                     dropout=config.dropout, activation="gelu", batch_first=True, norm_first=True)
        # nn.Transformer's layout (pre-norm layers, a final LayerNorm on each side), built from
        # its parts to turn off the nested-tensor path, which pre-norm layers cannot take.
        self.encoder = nn.TransformerEncoder(nn.TransformerEncoderLayer(**layer), config.n_encoder_layers,
                                             norm=nn.LayerNorm(d), enable_nested_tensor=False)
        self.decoder = nn.TransformerDecoder(nn.TransformerDecoderLayer(**layer), config.n_decoder_layers,
                                             norm=nn.LayerNorm(d))
        self.readout = nn.Parameter(torch.zeros(1, 1, d))  # the action token's query

    def tokens(self, points: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, N, 3) normalised points -> (B, M, 3) token positions, (B, M, feature_dim) tokens."""
        features = None
        for level in self.levels:
            points, features = level(points, features)
        return points, self.token_projection(features) + self.position_embedding(points)

    def forward(self, points: torch.Tensor) -> torch.Tensor:
        """(B, N, 3) normalised points -> (B, feature_dim)."""
        _, tokens = self.tokens(points)
        query = self.readout.expand(tokens.shape[0], -1, -1)
        return self.decoder(query, self.encoder(tokens))[:, 0]
