"""Variability measures on paths whose answer is known."""

import numpy as np
import pytest

from insertbench.demos.demo import Demo
from insertbench.demos.measures import approach_path_mm, approach_spread_mm, chord_residuals, duration_cv


def _vee(d, start=(0.0, 0.0, 0.0), n=101):
    """From start to start + (10, 0, 0) mm through the midpoint lifted by d along y."""
    s = np.linspace(0, 1, n)[:, None]
    p0, p1 = np.array(start), np.array(start) + [10.0, 0, 0]
    mid = (p0 + p1) / 2 + [0, d, 0]
    return np.where(s <= 0.5, p0 + 2 * s * (mid - p0), mid + (2 * s - 1) * (p1 - mid))


def test_straight_paths_have_no_spread_wherever_they_start():
    paths = [np.linspace([x, 0, 50], [0, 0, 4], 30) for x in (0.0, 10.0, 25.0)]
    assert approach_spread_mm(paths) < 1e-12


def test_same_shape_from_different_starts_has_no_spread():
    assert approach_spread_mm([_vee(3.0), _vee(3.0, start=(5.0, -7.0, 40.0))]) < 1e-9


def test_mirrored_bends_spread_by_the_bend_over_root_three():
    # Residuals are +-d * tri(s); the across-demo std at s is d * tri(s), whose RMS is d / sqrt(3).
    d = 6.0
    spread = approach_spread_mm([_vee(d), _vee(-d)], n_samples=201)
    assert spread == pytest.approx(d / np.sqrt(3), rel=0.01)


def test_chord_residuals_vanish_at_the_ends():
    res = chord_residuals(_vee(4.0), n_samples=51)  # odd: a sample at the bend
    assert np.allclose(res[[0, -1]], 0.0) and np.isclose(np.abs(res[:, 1]).max(), 4.0)


def test_duration_cv_is_sample_std_over_mean():
    assert duration_cv([10.0, 12.0]) == pytest.approx(np.sqrt(2.0) / 11.0)
    assert duration_cv([9.0, 9.0, 9.0]) == 0.0


@pytest.mark.parametrize("call", [lambda: approach_spread_mm([_vee(1.0)]), lambda: duration_cv([5.0]),
                                  lambda: chord_residuals(np.zeros((5, 3)))])
def test_degenerate_input_raises(call):
    with pytest.raises(ValueError):
        call()


def test_approach_path_ends_where_the_expert_first_aligns():
    T = 6
    rel = np.zeros((T + 1, 9))
    rel[:, :3] = np.arange(T + 1)[:, None] * 1e-3  # 1 mm per state
    demo = Demo(seed=0, observations={"rel_pose": rel}, actions=np.zeros((T, 9)), rel_pose_true=rel,
                labels=np.zeros((T, 1, 9)), labels_true=np.zeros((T, 1, 9)),
                phase=np.array(["approach", "pause", "approach", "align", "descend", "align"]))
    path = approach_path_mm(demo)
    assert np.allclose(path[:, 0], [0, 1, 2, 3])  # states 0..3: state 3 is where the first align action is taken
