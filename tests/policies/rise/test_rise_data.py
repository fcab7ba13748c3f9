import numpy as np
import pytest

from insertbench.policies.rise.data import action_chunks, training_pairs


def test_chunks_are_the_next_h_actions_holding_the_last(cloud_demo):
    actions = cloud_demo.actions
    chunks = action_chunks(actions, 20)
    T = len(actions)
    np.testing.assert_array_equal(chunks[0], actions[:20])
    np.testing.assert_array_equal(chunks[T - 5, :5], actions[T - 5:])
    np.testing.assert_array_equal(chunks[T - 5, 5:], np.repeat(actions[-1:], 15, axis=0))


def test_training_pairs_are_the_observed_cloud_and_the_actions_from_it(cloud_demo):
    clouds, chunks = training_pairs([cloud_demo, cloud_demo], horizon=20)
    T = cloud_demo.n_steps
    assert clouds.shape == (2 * T, 1024, 3) and clouds.dtype == np.float32 and chunks.shape == (2 * T, 20, 9)
    np.testing.assert_array_equal(clouds[T + 7], cloud_demo.observations["pointcloud"][7])
    np.testing.assert_array_equal(chunks[T + 7, 0], cloud_demo.actions[7])


def test_a_demo_without_clouds_is_refused_with_how_to_record_one(expert_demo):
    with pytest.raises(ValueError, match="--obs pose\\+pointcloud"):
        training_pairs([expert_demo], horizon=20)
