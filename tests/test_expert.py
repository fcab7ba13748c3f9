"""The privileged scripted expert solves the loosest and the tightest task through the
arm and the env's action space, and the blind push does not solve a start off the hole
(both run through the harness's episode loop, as ``insertbench eval`` runs them)."""

import gymnasium as gym
import pytest

import insertbench  # noqa: F401
from insertbench.harness.episode import EpisodeJob, run_episode
from insertbench.harness.protocol import is_privileged
from insertbench.harness.reference import blind_push, scripted


def _run(env_id, policy, seed, split):
    env = gym.make(env_id)
    job = EpisodeJob(env_id, split, index=0, seed=seed, policy_seed=0)
    return env, run_episode(env, policy, job, policy.observations, is_privileged(policy))


@pytest.mark.parametrize("env_id", ["InsertBench/Plug-v1", "InsertBench/MetalPart-0.01mm-v1"])
def test_expert_inserts_a_seeded_episode(env_id):
    env, result = _run(env_id, scripted(), seed=0, split="id")
    spec = env.unwrapped.task_spec
    assert result["success"] and result["physics_valid"] and result["failure_class"] is None
    assert result["final_depth_mm"] >= spec.success_depth_fraction * spec.insertion_depth_mm
    # Seated where the hole is: the lateral error is within the clearance.
    assert result["lateral_error_mm"] <= spec.clearance_mm


def _run_public(env_id, index):
    """``scripted`` on ``id`` episode ``index`` of the harness's public seeds, as the harness runs it."""
    env = gym.make(env_id, obs_mode="pose")  # as the harness makes it for ``scripted``
    policy, job = scripted(), EpisodeJob.of(env_id, "id", index)
    return env, policy, run_episode(env, policy, job, policy.observations, is_privileged(policy))


@pytest.mark.slow
@pytest.mark.parametrize("index", [3, 14])
def test_expert_frees_a_part_wedged_after_turning_in_the_grip(index):
    """MetalPart 0.01 mm, ``id`` episodes 3 and 14 of the public seeds jam once in the bore.
    In 3 the part turned 0.24 deg in the grip at the chamfer and wedged at that two-point
    tilt 3.5 mm in (10 um of clearance over the 2.4 mm between its contacts): backed off,
    the grasp re-read, it is straightened and seats. In 14 the 0.52 deg it wedged at is
    mostly the pads' elastic pivot, which springs back as the push comes off: read after
    that, the grasp does not turn the part past upright."""
    env, policy, result = _run_public("InsertBench/MetalPart-0.01mm-v1", index)
    assert result["success"] and result["physics_valid"] and result["failure_class"] is None
    assert policy._expert.retries == 1  # it did jam and back off, once
    assert result["lateral_error_mm"] <= env.unwrapped.task_spec.clearance_mm


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ["InsertBench/MetalPart-0.08mm-v1", "InsertBench/USBC-v1"])
@pytest.mark.parametrize("index", range(5))
def test_expert_inserts_the_first_public_episodes(env_id, index):
    _, _, result = _run_public(env_id, index)
    assert result["success"] and result["physics_valid"] and result["failure_class"] is None


def test_blind_push_from_a_start_off_the_hole_fails():
    env = gym.make("InsertBench/MetalPart-0.28mm-v1")
    _, info = env.reset(seed=1, options={"split": "train"})
    assert info["lateral_error_mm"] > 5.0  # this seed starts well off the hole axis
    _, result = _run("InsertBench/MetalPart-0.28mm-v1", blind_push(), seed=1, split="train")
    assert not result["success"] and result["failure_class"] in ("miss", "timeout")


def _world(T_b_t, T_t_s, T_s_e, goal_mm=15.0):
    """info of a part at T_t_s (target frame), held with T_s_e: what the expert reads."""
    return {"T_base_target": T_b_t, "T_base_source": T_b_t @ T_t_s, "T_base_ee": T_b_t @ T_t_s @ T_s_e,
            "insertion_depth_mm": -T_t_s[2, 3] * 1e3, "insertion_depth_goal_mm": goal_mm}


def test_approach_passes_the_via_point_then_reaches_the_hover():
    import numpy as np

    from insertbench import se3
    from insertbench.expert import ExpertConfig, ScriptedExpert

    via_mm = np.array([12.0, 6.0, 35.0])
    # No integral correction: with a perfect arm the part then follows the commanded path.
    expert = ScriptedExpert(30.0, ExpertConfig(via_point_mm=tuple(via_mm), integral_gain=0.0))
    T_b_t = se3.make_pose(se3.rot_z(0.2), (0.3, 0.05, 0.02))
    T_s_e = se3.make_pose(np.diag([-1.0, 1.0, -1.0]), (0.0, 0.0, 0.02))
    T_t_s = se3.make_pose(None, (0.02, -0.01, 0.05))
    path = []
    while expert.phase == "approach" and len(path) < 300:
        action = expert.act(_world(T_b_t, T_t_s, T_s_e))
        # A perfect arm: the part goes where the command puts it.
        T_t_s = se3.inverse(T_b_t) @ se3.pose9_to_pose(action) @ se3.inverse(T_s_e)
        path.append(T_t_s[:3, 3] * 1e3)
    path = np.array(path)
    assert expert.phase == "align"
    assert np.linalg.norm(path - via_mm, axis=1).min() < 1e-6  # through the via point ...
    assert np.allclose(path[-1], [0.0, 0.0, ExpertConfig().hover_mm], atol=1e-6)  # ... to the hover


def test_a_jam_in_the_bore_shows_as_the_backoff_phase():
    import numpy as np

    from insertbench import se3
    from insertbench.expert import ExpertConfig, ScriptedExpert

    cfg = ExpertConfig()
    expert = ScriptedExpert(30.0, cfg)
    expert.phase = "descend"
    T_b_t = se3.make_pose(None, (0.3, 0.0, 0.02))
    T_s_e = se3.make_pose(np.diag([-1.0, 1.0, -1.0]), (0.0, 0.0, 0.02))
    stuck = _world(T_b_t, se3.make_pose(None, (0.0, 0.0, -0.005)), T_s_e)  # 5 mm in, going nowhere
    phases = []
    for _ in range(40):
        expert.act(stuck)
        phases.append(expert.phase)
    first = phases.index("backoff")
    assert abs(first - cfg.stall_s * 30) <= 1.5 and expert.retries == 1  # after stall_s without progress
    n_back = phases[first:].index("descend")
    assert abs(n_back - 0.3 * 30) <= 1  # 0.3 s of backing off at 30 Hz, then it pushes again


@pytest.mark.parametrize("servo, straightens", [("ScriptedExpert", True), ("PoseServo", False)])
def test_a_backoff_straightens_a_part_turned_in_the_grip_since_the_touch(servo, straightens):
    """The grasp is frozen at the touch; a part that turned in the grip after it (at the
    chamfer) and wedged at that tilt is commanded upright under the grasp as it is now once
    the expert has backed off, so the hand turns to straighten it. ``pose-servo`` keeps its
    frozen grasp: in the bore the part's estimate carries the estimator's bias."""
    import numpy as np

    from insertbench import expert as expert_module
    from insertbench import se3
    from insertbench.expert import ExpertConfig

    cfg = ExpertConfig(contact_gain=0.0)  # the command as the logic shapes it, uncorrected
    expert = getattr(expert_module, servo)(30.0, cfg)
    expert.phase = "descend"
    T_b_t = se3.make_pose(None, (0.3, 0.0, 0.02))
    T_s_e0 = se3.make_pose(np.diag([-1.0, 1.0, -1.0]), (0.0, 0.0, 0.02))
    upright = se3.make_pose(None, (0.0, 0.0, -0.001))
    expert.act(_world(T_b_t, upright, T_s_e0))  # touches upright: the grasp freezes
    T_t_e = upright @ T_s_e0  # the hand stays; the part turns 0.24 deg in the grip and wedges
    tilted = se3.make_pose(se3.exp_so3(np.deg2rad([0.0, 0.24, 0.0])), (0.0, 0.0, -0.0035))
    T_s_e = se3.inverse(tilted) @ T_t_e
    stuck = _world(T_b_t, tilted, T_s_e)
    phases, tilt_deg = [], []
    for _ in range(40):
        action = expert.act(stuck)
        T_t_s_cmd = se3.inverse(T_b_t) @ se3.pose9_to_pose(action) @ se3.inverse(T_s_e)  # through the grasp now
        phases.append(expert.phase)
        tilt_deg.append(np.rad2deg(se3.angle_between_z_axes(np.eye(3), T_t_s_cmd[:3, :3])))
    first = phases.index("backoff")
    end = first + phases[first:].index("descend")  # backed off, the push is off: the grasp is read
    assert tilt_deg[:end] == pytest.approx([0.24] * end, abs=1e-9)  # held at the tilt it wedged at
    if straightens:
        assert max(tilt_deg[end:]) < 1e-9  # commanded upright from then on
    else:
        assert tilt_deg[end:] == pytest.approx([0.24] * (40 - end), abs=1e-9)


def test_search_offsets_go_out_and_back_within_their_size():
    import numpy as np

    from insertbench import se3
    from insertbench.expert import Search

    spiral, tilt = Search("spiral", 2.0, 0.3, 2.0, 0.5), Search("tilt", 1.0, 0.8, 0.0, 1.0)
    times = np.linspace(0.0, 2.0, 201)
    radii = np.array([np.linalg.norm(spiral.offset(t)[:2, 3]) for t in times]) * 1e3
    assert radii[0] < 1e-12 and radii[-1] < 1e-9 and radii.max() == pytest.approx(0.3, abs=1e-3)
    assert all(np.allclose(spiral.offset(t)[:3, :3], np.eye(3)) for t in times)  # lateral only
    angles = np.array([np.rad2deg(se3.rotation_angle(tilt.offset(t)[:3, :3])) for t in times / 2])
    assert angles[0] < 1e-9 and angles[-1] < 1e-6 and angles.max() == pytest.approx(0.8, abs=1e-3)
    axis = se3.log_so3(tilt.offset(0.5)[:3, :3])
    assert abs(axis[2]) < 1e-12 and np.arctan2(axis[1], axis[0]) == pytest.approx(1.0)  # about a horizontal axis
    assert all(np.allclose(tilt.offset(t)[:3, 3], 0.0) for t in times)  # about the tip
    with pytest.raises(ValueError):
        Search("wiggle")
    with pytest.raises(ValueError):
        Search("spiral", duration_s=0.0, size=0.3)


def test_an_in_bore_search_pushes_on_and_moves_the_command_then_descends_again():
    import numpy as np

    from insertbench import se3
    from insertbench.expert import ExpertConfig, ScriptedExpert, Search

    cfg = ExpertConfig(contact_gain=0.0)  # the command as the search shapes it, uncorrected
    chosen = []

    def choose(depth_mm):
        chosen.append(depth_mm)
        return Search("spiral", 1.0, 0.3, 2.0, 0.0)

    expert = ScriptedExpert(30.0, cfg, choose_search=choose)
    expert.phase = "descend"
    T_b_t = se3.make_pose(None, (0.3, 0.0, 0.02))
    T_s_e = se3.make_pose(np.diag([-1.0, 1.0, -1.0]), (0.0, 0.0, 0.02))
    stuck = _world(T_b_t, se3.make_pose(None, (0.0, 0.0, -0.005)), T_s_e)  # 5 mm in, going nowhere
    phases, lateral_mm, z_mm = [], [], []
    for _ in range(60):  # the stall (0.7 s), the spiral (1 s), a little descent
        action = expert.act(stuck)
        T_t_s_cmd = se3.inverse(T_b_t) @ se3.pose9_to_pose(action) @ se3.inverse(T_s_e)
        phases.append(expert.phase)
        lateral_mm.append(np.linalg.norm(T_t_s_cmd[:2, 3]) * 1e3)
        z_mm.append(T_t_s_cmd[2, 3] * 1e3)
    first = phases.index("spiral")
    assert abs(first - cfg.stall_s * 30) <= 1.5 and expert.retries == 1 and chosen == [pytest.approx(5.0)]
    n_spiral = phases[first:].index("descend")
    assert abs(n_spiral - 30) <= 1  # its 1 s, then the descent again
    during = slice(first, first + n_spiral)
    assert max(lateral_mm[during]) == pytest.approx(0.3, abs=0.01) and lateral_mm[first + n_spiral] < 1e-6
    assert max(z_mm[during]) <= -5.0 + 1e-9  # it keeps pushing (no lift, unlike a back-off)


def test_an_in_bore_search_can_begin_without_a_stall():
    import numpy as np

    from insertbench import se3
    from insertbench.expert import ScriptedExpert, Search

    expert = ScriptedExpert(30.0)
    spiral = Search("spiral", 1.0, 0.3, 2.0, 0.0)
    assert not expert.start_search(spiral) and expert.phase == "approach"  # only while descending
    with pytest.raises(ValueError, match="in-bore search"):
        expert.start_search(Search("retract"))
    expert.phase = "descend"
    T_b_t = se3.make_pose(None, (0.3, 0.0, 0.02))
    T_s_e = se3.make_pose(np.diag([-1.0, 1.0, -1.0]), (0.0, 0.0, 0.02))
    moving = [_world(T_b_t, se3.make_pose(None, (0.0, 0.0, -0.002 - 1e-4 * k)), T_s_e) for k in range(40)]
    expert.act(moving[0])
    assert expert.start_search(spiral) and expert.retries == 1
    assert not expert.start_search(spiral)  # one at a time
    phases = [(expert.act(info), expert.phase)[1] for info in moving[1:]]
    assert phases[:29] == ["spiral"] * 29 and phases[30:] == ["descend"] * 9  # its 1 s, at once, then on down
