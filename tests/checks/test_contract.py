"""The physics validity contract (docs/physics.md), on the shipped model, for every
registered id (and an unregistered MetalPart clearance).

Expected values come from TaskSpec numbers alone (``contract.expected_facets`` re-derives
the clearance along each wall normal from the dimensions); measured values from MuJoCo.
"""


import gymnasium as gym
import numpy as np
import pytest

import insertbench  # noqa: F401  (registers the ids)
from insertbench.checks import contract
from insertbench.checks.contract import expected_facets, expected_min_distance, expected_travel
from insertbench.tasks import registered_ids

ALL_IDS = list(registered_ids())
UM = 1e-6


def make(env_id, **kwargs):
    return gym.make(env_id, pose_noise="none", **kwargs).unwrapped  # the physics, not the perception


def make_for_push(env_id, **kwargs):
    """The push checks' env: the hand of ``contract.PUSH_COMPLIANCE`` (why: its comment)."""
    return make(env_id, compliance=contract.PUSH_COMPLIANCE, **kwargs)


def test_facet_model_matches_the_task_numbers():
    spec = make("InsertBench/USBC-v1").task_spec
    # Along x the rounded ends give the 8.34 - 8.25 mm clearance; the flats 2.56 - 2.40 mm.
    assert expected_travel(spec, (1, 0)) == pytest.approx(0.045e-3, abs=1e-12)
    assert expected_facets(spec)[1][0] == pytest.approx(0.08e-3, abs=1e-12)


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_modelled_clearance_is_the_task_clearance(env_id):
    """Item 12: min signed distance = per-side gap within 0.1 um, at 10 depths, centred and
    shifted by half the gap in +-x and +-y."""
    env = make(env_id)
    spec = env.task_spec
    gap_m = spec.gap_mm * 1e-3
    for depth in contract.clearance_depths_m(spec):
        for dx, dy in contract.clearance_shifts_m(spec):
            measured = contract.clearance_distances(env, contract.aligned(depth, dx, dy)).min()
            assert abs(measured - expected_min_distance(spec, dx, dy)) < 0.1 * UM, (depth, dx, dy, measured)
    assert expected_min_distance(spec, 0, 0) == pytest.approx(gap_m, abs=1e-15)


def test_unregistered_clearance_is_modelled_too():
    env = make("InsertBench/MetalPart-v1", clearance_mm=0.05)
    for depth in (2e-3, 8e-3, 14e-3):
        d = contract.clearance_distances(env, contract.aligned(depth))
        assert abs(d.min() - 0.025e-3) < 0.1 * UM


@pytest.mark.parametrize("clearance_mm", [-0.005, -0.01])
def test_interference_never_enters(clearance_mm):
    """Item 13: a 10 N push leaves the tip no more than 0.05 mm below the depth where the
    part's full width meets the chamfer's lower edge (the edge itself for a sharp tip; the
    edge break's round enters by the height at which it is as wide as the hole)."""
    env = make_for_push("InsertBench/MetalPart-v1", clearance_mm=clearance_mm)
    result = contract.push(env, contract.aligned(0.5e-3), (0.0, 0.0, -10.0), duration_s=2.0)
    stop_m = contract.interference_stop_m(env.task_spec)
    assert result.depth_m.max() <= stop_m + 0.05e-3
    # And it really was pushed onto the chamfer (not held back by the arm).
    assert result.depth_m[-1] > stop_m - 0.05e-3


# Tasks v1 at 0.01 mm wedged at 4.52 mm under this push at two physics steps per contact time
# constant (tilting 0.17 deg); at four it seats (14.9995 mm; docs/physics.md).
@pytest.mark.parametrize("env_id", ALL_IDS + ["MetalPart-0.05"])
def test_every_positive_clearance_enters(env_id):
    """Item 14: an aligned part inserts fully under a 10 N push; steady penetration <= 10 % of the gap."""
    env = (make_for_push("InsertBench/MetalPart-v1", clearance_mm=0.05) if env_id == "MetalPart-0.05"
           else make_for_push(env_id))
    spec = env.task_spec
    start = contract.aligned(spec.chamfer_mm * 0.5e-3)  # tip halfway down the chamfer
    result = contract.push(env, start, (0.0, 0.0, -10.0), duration_s=2.0)
    assert result.physics_valid
    assert result.depth_m[-1] >= spec.success_depth_fraction * spec.insertion_depth_mm * 1e-3
    assert result.bore_penetration_m[-1] <= 0.1 * spec.gap_mm * 1e-3
    print(f"{env_id}: final depth {result.depth_m[-1] * 1e3:.4f} mm, "
          f"transient penetration {result.max_penetration_m / UM:.2f} um")


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_lateral_play_equals_clearance(env_id):
    """Item 15: +-1 N along x_t and y_t moves the part by the clearance, at 3 depths, within
    0.5 um (or 0.5 % of a looser clearance: a 4 mm pin that drifts 30 um sideways in its
    round bore under a push along y travels 2 um less, in any round bore)."""
    env = make(env_id)
    spec = env.task_spec
    for fraction in contract.LATERAL_PLAY_DEPTH_FRACTIONS:
        depth = fraction * spec.insertion_depth_mm * 1e-3
        for axis in (0, 1):
            direction = np.eye(2)[axis]
            expected = expected_travel(spec, direction) + expected_travel(spec, -direction)
            tolerance = max(0.5 * UM, 0.005 * expected)
            m = contract.lateral_play(env, depth, axis)
            assert abs(m.play_m - expected) <= tolerance, (depth, axis, m.play_m, expected)
            # Pressed against a wall by 1 N: steady penetration within 10 % of the gap.
            assert m.steady_penetration_m <= 0.1 * spec.gap_mm * 1e-3
            assert m.physics_valid


@pytest.mark.parametrize("env_id", ["InsertBench/MetalPart-0.01mm-v1", "InsertBench/USBC-v1"])
def test_driven_through_a_wall_is_flagged_and_not_counted(env_id):
    """Item 16: an absurd force drives the part into the wall; the episode is invalid, not a success."""
    env = make(env_id)
    spec = env.task_spec
    seated = contract.aligned(spec.insertion_depth_mm * 1e-3 - 0.2e-3)  # deep enough to succeed
    result = contract.push(env, seated, (2000.0, 0.0, 0.0), duration_s=1.0, servo="frozen", ramp_s=0.05)
    assert not result.physics_valid
    assert result.failure_class == "physics_invalid"
    _, info = env.observe()
    assert info["is_success"] is False and info["physics_valid"] is False
    assert info["max_bore_penetration_um"] > 0.5 * spec.gap_mm * 1e3


# The seat impact must go deeper than half the gap (the duration rule's threshold) to test
# that rule: at four physics steps per contact time constant a 10 N push lands USB-C's shell
# 10 um deep (half its gap: 22.5 um), a 30 N push 35 um. MetalPart 0.01 mm lands 0.63 um deep
# at 10 N and 2.34 um at 30 N, under its 2.5 um: no short impact there to test the rule on.
SEAT_IMPACT_PUSH_N = 30.0


@pytest.mark.parametrize("env_id", ["InsertBench/USBC-v1"])
def test_short_impacts_do_not_invalidate(env_id):
    """Item 16: the seat impact of a pushed part is reported but leaves the physics valid."""
    env = make_for_push(env_id)
    result = contract.push(env, contract.aligned(0.4e-3), (0.0, 0.0, -SEAT_IMPACT_PUSH_N), duration_s=2.0)
    _, info = env.observe()
    assert info["physics_valid"]
    assert info["max_penetration_um"] > 0.5 * env.task_spec.gap_mm * 1e3  # an impact happened
    assert result.max_penetration_m == pytest.approx(info["max_penetration_um"] * UM)
