"""Compliance modes (insertbench/sim/compliance.py): each mode's measured stiffness against
its table's prediction (insertbench/checks/stiffness.py measures, as benchmarks/compliance.py),
the modes' order, bad names refused, determinism per mode."""

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import insertbench  # noqa: F401  (registers the ids)
from insertbench import se3
from insertbench.env import InsertionEnv
from insertbench.checks import contract, stiffness
from insertbench.checks.contract import expected_min_distance, expected_travel
from insertbench.sim.compliance import MODES, Compliance, mean_distance_in_rectangle, resolve_compliance
from insertbench.sim.scene import PAD_JOINTS, RCC_JOINTS

TASK = ("MetalPart", 0.08)


def _env(mode, task=TASK):
    return InsertionEnv(*task, pose_noise="none", compliance=mode)


def _series(*stiffnesses):
    return 1.0 / sum(1.0 / k for k in stiffnesses)


@pytest.fixture(scope="module")
def measured():
    """Both lateral axes of every mode, and of each mode's servos with rigid pads and no
    module (what the module or the pads act in series with)."""
    tables = dict(MODES)
    for name, mode in MODES.items():
        tables[f"{name}-bare"] = dataclasses.replace(mode, name=f"{name}-bare", module=None, pads=None)
    out = {}
    for name, table in tables.items():
        env = _env(table)
        out[name] = (stiffness.axis_compliance(env, 0), stiffness.axis_compliance(env, 1))
    return out


def test_mean_distance_in_rectangle():
    # Unit square: (sqrt 2 + ln(1 + sqrt 2)) / 6 from its centre.
    assert mean_distance_in_rectangle(1.0, 1.0) == pytest.approx((math.sqrt(2) + math.log(1 + math.sqrt(2))) / 6)
    # A long thin strip: b / 4 (the mean of |y| over [-b/2, b/2]).
    assert mean_distance_in_rectangle(1e-6, 1.0) == pytest.approx(0.25, rel=1e-4)
    with pytest.raises(ValueError):
        mean_distance_in_rectangle(0.0, 1.0)


def test_unknown_mode_is_refused():
    with pytest.raises(ValueError, match="unknown compliance mode 'soft'.*aloha"):
        gym.make("InsertBench/MetalPart-0.08mm-v1", compliance="soft")
    assert resolve_compliance("rcc") is MODES["rcc"]


@pytest.mark.parametrize("mode", list(MODES))
def test_each_mode_has_the_joints_of_its_table(mode):
    env = _env(mode)
    names = {env.model.joint(j).name for j in range(env.model.njnt)}
    table = MODES[mode]
    assert set(RCC_JOINTS) <= names if table.module is not None else not set(RCC_JOINTS) & names
    assert set(PAD_JOINTS) <= names if table.pads is not None else not set(PAD_JOINTS) & names
    kp = env.model.actuator_gainprm[env.ids.arm_actuators, 0]
    np.testing.assert_array_equal(kp, table.servos.kp)
    np.testing.assert_array_equal(env.model.dof_damping[env.ids.arm_dof], table.servos.damping)


def test_rcc_is_its_module_in_series_with_stiff_servos_centred_at_the_tip(measured):
    module = MODES["rcc"].module
    for axis in (0, 1):
        rcc, bare = measured["rcc"][axis], measured["rcc-bare"][axis]
        assert rcc.lateral_n_per_m == pytest.approx(_series(module.lateral_n_per_m, bare.lateral_n_per_m), rel=0.02)
        assert rcc.tilt_nm_per_rad == pytest.approx(_series(module.tilt_nm_per_rad, bare.tilt_nm_per_rad), rel=0.02)
        # The module dominates: within 10 % of its own springs; compliance centre at the tip.
        assert rcc.lateral_n_per_m == pytest.approx(module.lateral_n_per_m, rel=0.1)
        assert abs(rcc.centre_height_m) < 5e-3


def test_aloha_pads_pivot_elastically_then_slip_at_the_slip_torque(measured):
    env = _env("aloha")
    pads, spec = MODES["aloha"].pads, env.task_spec
    # Across the jaw axis the part turns on both pads' twist springs, in series with the servos.
    aloha, bare = measured["aloha"][0], measured["aloha-bare"][0]
    predicted = _series(2 * pads.twist_stiffness_per_pad(spec), bare.tilt_nm_per_rad)
    assert aloha.tilt_nm_per_rad == pytest.approx(predicted, rel=0.05)
    # ... its compliance centre comes down from the servos' towards the pads (grasp_height above the tip).
    assert aloha.centre_height_m < 0.5 * bare.centre_height_m
    assert aloha.centre_height_m > spec.grasp_height_mm * 1e-3
    # Along the jaw axis the pads do not pivot: the servos alone.
    assert measured["aloha"][1].tilt_nm_per_rad == pytest.approx(measured["aloha-bare"][1].tilt_nm_per_rad, rel=1e-3)
    predicted_slip = pads.slip_torque(spec, env.physics.grip_force_n)
    assert stiffness.slip_torque(env) == pytest.approx(predicted_slip, rel=0.05)


def test_stiff_is_stiffer_than_aloha(measured):
    for axis in (0, 1):
        stiff, aloha = measured["stiff"][axis], measured["aloha"][axis]
        assert stiff.lateral_n_per_m > 10 * aloha.lateral_n_per_m
        assert stiff.tilt_nm_per_rad > 5 * aloha.tilt_nm_per_rad


@pytest.mark.parametrize("mode", list(MODES))
def test_same_seed_same_episode(mode):
    """Two envs, the same seed and actions (a descent onto the hole): bit-identical episodes."""
    runs = []
    for _ in range(2):
        env = gym.make("InsertBench/MetalPart-0.08mm-v1", compliance=mode).unwrapped
        obs, info = env.reset(seed=7, options={"split": "id"})
        T_e = info["T_base_ee"].copy()
        trace = [np.concatenate([obs["rel_pose"], obs["ee_pose"], info["T_base_source"].ravel()])]
        for k in range(20):
            T_cmd = T_e.copy()
            T_cmd[2, 3] -= 0.002 * k
            obs, _, _, _, info = env.step(se3.pose_to_pose9(T_cmd))
            trace.append(np.concatenate([obs["rel_pose"], obs["ee_pose"], info["T_base_source"].ravel(),
                                         env.data.qpos.copy()]))
        runs.append(trace)
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)


def test_a_table_can_be_passed_as_it_is():
    table = Compliance("custom", MODES["aloha"].servos, None, None)
    env = _env(table)
    assert env.physics.compliance is table and env.ids.compliance_qpos.size == 0


# The physics contract (tests/sim/test_contract.py runs it on the default mode) in the other
# modes: clearances within 0.1 um, interference blocks, lateral play = the clearance.
OTHER_MODES = [m for m in MODES if m != "aloha"]


@pytest.mark.parametrize("mode", OTHER_MODES)
@pytest.mark.parametrize("task", [("MetalPart", 0.01), ("USBC", None)])
def test_contract_clearance_and_lateral_play_in_every_mode(mode, task):
    env = _env(mode, task)
    spec = env.task_spec
    for depth in contract.clearance_depths_m(spec)[::3]:
        for dx, dy in contract.clearance_shifts_m(spec):
            measured = contract.clearance_distances(env, contract.aligned(depth, dx, dy)).min()
            assert abs(measured - expected_min_distance(spec, dx, dy)) < 0.1e-6
    depth = 0.8 * spec.insertion_depth_mm * 1e-3
    for axis in (0, 1):
        direction = np.eye(2)[axis]
        expected = expected_travel(spec, direction) + expected_travel(spec, -direction)
        # The push must carry the tip across the gap against the arm (1 N moves it 0.36 mm on
        # the rcc module, 25-40 um on stiff servos): 3 N against the wall plus what the arm's
        # lateral stiffness k takes over half the play. k is the small-signal stiffness at the
        # centre; over the play the stiff servos take more (with 1 N to spare the stiff USB-C
        # part stopped 0.76 um short of the wall after 1 s, with 3 N 0.1 um past the clearance).
        k = stiffness.axis_compliance(env, axis).lateral_n_per_m
        play = contract.lateral_play(env, depth, axis, force_n=3.0 + k * expected / 2)
        assert abs(play.play_m - expected) <= max(0.5e-6, 0.005 * expected), (axis, play.play_m, expected)
        assert play.steady_penetration_m <= 0.1 * spec.gap_mm * 1e-3
        assert play.physics_valid


@pytest.mark.parametrize("mode", OTHER_MODES)
def test_contract_interference_never_enters_in_every_mode(mode):
    env = _env(mode, ("MetalPart", -0.01))
    result = contract.push(env, contract.aligned(0.5e-3), (0.0, 0.0, -10.0), duration_s=2.0)
    stop_m = contract.interference_stop_m(env.task_spec)  # where the tip's round is as wide as the hole
    assert result.depth_m.max() <= stop_m + 0.05e-3
    assert result.depth_m[-1] > stop_m - 0.05e-3  # it was pushed onto the chamfer


def test_measuring_needs_an_env_without_pose_noise():
    env = InsertionEnv(*TASK, pose_noise="foundationpose")
    with pytest.raises(ValueError, match="pose_noise='none'"):
        stiffness.axis_compliance(env, 0)
