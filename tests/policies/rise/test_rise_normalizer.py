import numpy as np
import pytest

from insertbench.policies.rise.data import training_pairs
from insertbench.policies.rise.normalizer import RiseNormalizer


def test_normaliser_keeps_the_shape_and_spans_the_longest_side(cloud_demo):
    clouds, chunks = training_pairs([cloud_demo], horizon=20)
    with_empty = np.concatenate([clouds, np.zeros((3, 1024, 3), np.float32)])  # "no point left" clouds
    norm = RiseNormalizer.fit(with_empty, chunks.reshape(-1, 9))
    assert norm == RiseNormalizer.fit(clouds, chunks.reshape(-1, 9))  # the empty clouds are left out
    x = norm.normalize_points(clouds).reshape(-1, 3)
    extent = x.max(0) - x.min(0)
    assert extent.max() == pytest.approx(2.0, abs=1e-5) and np.all(np.abs(x) <= 1 + 1e-5)
    # One scale for all axes: distances shrink by one factor.
    a, b = clouds[0, 0], clouds[0, 1]
    assert np.linalg.norm(norm.normalize_points(a) - norm.normalize_points(b)) == \
        pytest.approx(np.linalg.norm(a - b) / norm.points_scale, rel=1e-5)
    assert RiseNormalizer.from_dict(norm.to_dict()) == norm
    with pytest.raises(ValueError, match="every training point cloud is empty"):
        RiseNormalizer.fit(np.zeros((2, 8, 3)), chunks.reshape(-1, 9))
