import numpy as np
import pytest
import torch

from insertbench.policies.rise.config import RiseConfig
from insertbench.policies.rise.encoder import PointCloudEncoder, SetAbstraction, farthest_point_indices
from rise_helpers import tiny_config


def test_farthest_point_sampling_spreads_over_the_cloud():
    # Two tight clusters 1 m apart and one far point: three samples take one of each.
    rng = np.random.default_rng(0)
    cloud = np.concatenate([rng.normal(0, 1e-3, (50, 3)), rng.normal(0, 1e-3, (50, 3)) + [1, 0, 0], [[0, 0, 5]]])
    idx = farthest_point_indices(torch.tensor(cloud[None], dtype=torch.float32), 3)[0]
    assert idx[0] == 0 and idx[1] == 100 and 50 <= idx[2] < 100


def test_the_first_level_takes_evenly_strided_points_and_the_next_farthest_ones():
    encoder = PointCloudEncoder(tiny_config())
    first, second = encoder.levels
    cloud = torch.randn(2, 1024, 3)
    assert first.strided and not second.strided
    assert first.centroid_indices(cloud).tolist() == [list(range(0, 1024, 16))] * 2  # 64 centroids
    torch.testing.assert_close(second.centroid_indices(cloud[:, :64]), farthest_point_indices(cloud[:, :64], 16))


def test_set_abstraction_pools_each_centroids_nearest_points():
    torch.manual_seed(0)
    level = SetAbstraction(n_centroids=2, n_neighbours=3, in_dim=0, out_dim=8)
    points = torch.tensor([[[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0], [1, 0, 0], [1.01, 0, 0], [1, 0.01, 0]]],
                          dtype=torch.float32)
    centroids, features = level(points, None)
    assert centroids.shape == (1, 2, 3) and features.shape == (1, 2, 8)
    # Moving a point of the far cluster changes the far centroid's feature only.
    moved = points.clone()
    moved[0, 4, 1] += 0.005
    _, features_moved = level(moved, None)
    torch.testing.assert_close(features_moved[0, 0], features[0, 0])
    assert (features_moved[0, 1] - features[0, 1]).abs().max() > 1e-4


@pytest.mark.parametrize("size", ["cpu", "paper"])
def test_sizes_give_one_feature_per_cloud(size):
    config = RiseConfig.for_size(size)
    assert config.down_dims == {"cpu": (64, 128), "paper": (256, 512)}[size]
    encoder = PointCloudEncoder(config).eval()
    with torch.no_grad():
        positions, tokens = encoder.tokens(torch.randn(2, config.n_points, 3))
        feature = encoder(torch.randn(2, config.n_points, 3))
    assert positions.shape == (2, config.n_centroids[-1], 3)
    assert tokens.shape == (2, config.n_centroids[-1], config.feature_dim)
    assert feature.shape == (2, config.feature_dim)


def test_a_rows_feature_does_not_depend_on_the_rest_of_its_batch():
    torch.manual_seed(0)
    encoder = PointCloudEncoder(tiny_config()).eval()
    clouds = torch.randn(3, 1024, 3)
    with torch.no_grad():
        together = encoder(clouds)
        alone = encoder(clouds[1:2])
    torch.testing.assert_close(together[1:2], alone, rtol=0, atol=1e-5)
    assert (together[0] - together[1]).abs().max() > 1e-3


def test_config_refuses_levels_that_grow_and_heads_that_do_not_divide():
    with pytest.raises(ValueError, match="at most the points"):
        RiseConfig(n_centroids=(256, 512), sa_widths=(64, 128))
    with pytest.raises(ValueError, match="divisible by n_heads"):
        RiseConfig(feature_dim=100, n_heads=8)
    with pytest.raises(ValueError, match="unknown size"):
        RiseConfig.for_size("huge")
    config = RiseConfig.for_size("paper")
    assert RiseConfig.from_dict(config.to_dict() | {"n_centroids": [512, 128]}) == config
