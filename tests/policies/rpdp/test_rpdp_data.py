import numpy as np
import pytest
import torch

from insertbench.policies.rpdp.data import demo_frame, training_samples
from insertbench.policies.rpdp.rgbd import encoder_input, frame_of, stack_frames


def test_rgbd_recording_has_the_pose_datasets_labels(rgbd_demo, expert_demo):
    """The same seeds with the crops recorded: the same episode, bit for bit (the images have
    their own random generator)."""
    np.testing.assert_array_equal(rgbd_demo.labels, expert_demo.labels)
    for key in expert_demo.observations:
        np.testing.assert_array_equal(rgbd_demo.observations[key], expert_demo.observations[key])
    assert rgbd_demo.observations["rgb"].shape == (rgbd_demo.n_steps + 1, 96, 96, 3)


def test_samples_pair_every_step_with_its_crop_and_the_demos_seated_goal(rgbd_demo, K_full):
    obs, chunks, images = training_samples([rgbd_demo, rgbd_demo], 20, K_full, crop_size=96)
    T = rgbd_demo.n_steps
    assert obs.shape == (2 * T, 9) and images.current[0].shape == (2 * T, 96, 96, 3)
    idx = torch.tensor([3, T + 5])
    current, goal = images.batch(idx, 0.05)
    assert current.shape == goal.shape == (2, 6, 96, 96)
    step3 = {k: v[3] for k, v in rgbd_demo.observations.items()}
    torch.testing.assert_close(current[0], encoder_input(*stack_frames([frame_of(step3, K_full)]), 0.05)[0])
    last = demo_frame(rgbd_demo, -1, K_full)
    assert np.array_equal(images.goal[0][images.goal_index[T + 5]].numpy(), last.rgb)
    # The seated goal: the demonstration's final crop.
    assert np.array_equal(last.rgb, rgbd_demo.observations["rgb"][-1])
    with pytest.raises(ValueError, match="--crop-size 128"):
        training_samples([rgbd_demo], 20, K_full, crop_size=128)


def test_pose_only_demos_are_refused_with_the_command_to_record_crops(expert_demo, K_full):
    with pytest.raises(ValueError, match="--obs pose\\+rgbd"):
        training_samples([expert_demo], 20, K_full, crop_size=96)
