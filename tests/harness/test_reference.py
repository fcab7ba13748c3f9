"""The reference policies: random seeded from task_info alone and bounded, blind push finished at rest."""

import numpy as np
import pytest

from insertbench import se3
from insertbench.harness.protocol import TaskInfo, check_policy, is_privileged
from insertbench.harness.reference import RandomWalkConfig, blind_push, random_walk, scripted

START = se3.make_pose(se3.rot_x(np.pi), (0.3, 0.0, 0.1))


def _actions(policy, seed, n=300):
    policy.reset(TaskInfo("InsertBench/Plug-v0", "id", 30.0, "pose", None, seed=seed))
    return np.array([policy.act({"ee_pose": se3.pose_to_pose9(START)}) for _ in range(n)])


def test_random_walk_replays_from_its_seed_and_differs_between_seeds():
    policy = random_walk()
    a, b, c = _actions(policy, 5), _actions(policy, 5), _actions(policy, 6)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    assert check_policy(policy) == ("ee_pose",) and not is_privileged(policy)


def test_random_walk_stays_in_its_box_around_the_start():
    cfg = RandomWalkConfig()
    acts = _actions(random_walk(), 11, n=2000)
    offset_mm = (acts[:, :3] - START[:3, 3]) * 1e3
    assert np.all(np.abs(offset_mm[:, :2]) <= cfg.lateral_mm + 1e-9)
    assert np.all((offset_mm[:, 2] >= -cfg.down_mm - 1e-9) & (offset_mm[:, 2] <= cfg.up_mm + 1e-9))
    angles = [np.rad2deg(se3.rotation_angle(START[:3, :3].T @ T[:3, :3])) for T in se3.pose9_to_pose(acts)]
    assert max(angles) <= cfg.tilt_deg + 1e-6
    assert np.ptp(offset_mm[:, 0]) > 10  # it does wander


@pytest.mark.parametrize("factory", [scripted, blind_push, random_walk])
def test_reference_policies_take_no_checkpoint(factory, tmp_path):
    with pytest.raises(ValueError, match="no checkpoint"):
        factory(str(tmp_path / "x.pt"))


def test_blind_push_is_finished_once_the_hand_rests_and_not_while_it_descends():
    policy = blind_push(rest_s=1.0, rest_mm=2.0)
    policy.reset(TaskInfo("x", "id", 30.0, "pose", None, seed=0))
    pose = np.array([0.3, 0.0, 0.10, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0])
    for _ in range(60):  # descending at 10 mm/s: never at rest
        policy.act({"ee_pose": pose})
        pose = pose - np.array([0, 0, 1e-2 / 30, 0, 0, 0, 0, 0, 0])
        assert not policy.finished()
    for k in range(31):  # blocked, with 0.3 mm of reading noise
        policy.act({"ee_pose": pose + np.array([0, 0, 3e-4 * (-1) ** k, 0, 0, 0, 0, 0, 0])})
    assert policy.finished()
