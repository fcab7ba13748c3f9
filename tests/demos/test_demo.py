"""Relative-pose labels: the observed future, padded with the last pose, copied bit for bit."""

import numpy as np
import pytest

from insertbench.demos.demo import future_labels


def test_labels_are_the_next_h_poses_with_the_last_repeated():
    rng = np.random.default_rng(0)
    poses = rng.normal(size=(7, 9))
    labels = future_labels(poses, horizon=4)
    assert labels.shape == (7, 4, 9)
    for t in range(7):
        future = poses[t + 1:t + 5]
        padded = np.concatenate([future, np.repeat(poses[-1:], 4 - len(future), axis=0)])
        assert np.array_equal(labels[t], padded)
    assert np.array_equal(labels[-1], np.repeat(poses[-1:], 4, axis=0))  # past the end: the last pose


def test_horizon_longer_than_the_episode_repeats_the_last_pose():
    poses = np.arange(18.0).reshape(2, 9)
    labels = future_labels(poses, horizon=20)
    assert np.array_equal(labels[0], np.repeat(poses[1:], 20, axis=0))


@pytest.mark.parametrize("poses, horizon", [(np.zeros((0, 9)), 3), (np.zeros(9), 3), (np.zeros((4, 9)), 0)])
def test_bad_input_raises(poses, horizon):
    with pytest.raises(ValueError):
        future_labels(poses, horizon)
