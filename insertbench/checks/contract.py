"""Measurements behind the physics validity contract (docs/physics.md).

These are the procedures the contract tests run on the shipped model, kept here so that
the asset checks and benchmark scripts measure the same way:
- ``clearance_distances``: the part placed kinematically in the hole, signed distances
  to the fixture by ``mj_geomDistance``;
- ``push``: the part held in the gripper, an external force at its centre of mass
  (``xfrc_applied``) for a given simulated time, the arm either following its current
  pose (so the push, not the servo, decides the motion) or frozen at a commanded pose.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from insertbench import se3
from insertbench.env import InsertionEnv
from insertbench.sim.compliance import ALOHA_SERVOS, RCC_MODULE, Compliance
from insertbench.sim.scene import set_part_poses

# The hand the push checks (entry under a push, impacts, interference) push with: ALOHA's
# servos with a remote-centre module at the part tip (tasks v0's compliance). The checks
# test the mating geometry and the contact physics, which no compliance mode changes; a
# push with the command's orientation held needs a hand that yields about the tip, or the
# arm's own tilt under the load (about 0.8 deg on `aloha`'s pitch servos) wedges the part
# and the check measures the arm, not the fit. Clearances and lateral play are measured in
# every mode (tests/sim/test_compliance.py).
PUSH_COMPLIANCE = Compliance("contract push: ALOHA servos + tip module", ALOHA_SERVOS, RCC_MODULE, None)

DISTMAX_M = 1e-3  # geom pairs farther apart than this report 1 mm; all we test is closer


# ------------------------------------------------------------------ expected, from TaskSpec numbers
def expected_facets(spec):
    """(unit normals (n, 2), gaps (n,) in m) of the hole's walls around the centred part,
    from the TaskSpec numbers: the free space is bounded by these lines."""
    gx, gy = spec.clearance_mm / 2e3, spec.clearance_y / 2e3
    if spec.family == "MetalPart":
        return np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], float), np.array([gx, gx, gy, gy])
    if spec.family == "Plug":  # round bores, facets tangent to the bore circle
        a = 2 * np.pi * np.arange(spec.n_facets) / spec.n_facets
        return np.c_[np.cos(a), np.sin(a)], np.full(spec.n_facets, gx)
    # USB-C: two flats and the faceted ends of two stadiums with different end circles.
    r, R = spec.part_y_mm / 2e3, spec.hole_y_mm / 2e3
    c_p, c_r = spec.part_x_mm / 2e3 - r, spec.hole_x_mm / 2e3 - R
    n = spec.n_facets // 2
    normals, gaps = [[0, 1], [0, -1]], [R - r, R - r]
    for k in range(1, n):
        a = -np.pi / 2 + k * np.pi / n
        for sign in (1, -1):
            normals.append([sign * math.cos(a), math.sin(a)])
            gaps.append(R - r + (c_r - c_p) * math.cos(a))
    return np.array(normals), np.array(gaps)


def expected_min_distance(spec, dx, dy):
    normals, gaps = expected_facets(spec)
    return float(np.min(gaps - normals @ np.array([dx, dy])))


def expected_travel(spec, direction):
    """How far the centred part moves along ``direction`` before touching a wall."""
    normals, gaps = expected_facets(spec)
    along = normals @ np.asarray(direction, float)
    return float(np.min(gaps[along > 1e-12] / along[along > 1e-12]))



def faces_above_tip_m(spec) -> float:
    """Height above the tip where the part's mating faces begin: its edge break (the round
    below is not a mating face)."""
    return spec.part_edge_break_mm * 1e-3


def interference_stop_m(spec) -> float:
    """Tip depth at which a MetalPart wider than its hole (clearance < 0) meets the chamfer's
    lower edge with its full width: the edge itself for a sharp tip; with an edge break of
    radius r and an interference of i per side, the height above the tip where the round
    is i narrower than the faces, r - sqrt(r^2 - (r - i)^2), lower."""
    r, i = spec.part_edge_break_mm * 1e-3, -spec.clearance_mm / 2 * 1e-3
    if not i > 0:
        raise ValueError(f"{spec.name} is no interference fit (clearance {spec.clearance_mm} mm)")
    above = r - math.sqrt(r**2 - (r - i) ** 2) if i < r else 0.0
    return spec.chamfer_mm * 1e-3 + above


def clearance_depths_m(spec) -> np.ndarray:
    """The 10 depths of the clearance check: the part's faces 0.2 mm or more below the
    chamfer, the tip clear of the seat (the floor, or for Plug the body on the socket face)
    by 0.5 mm."""
    first = spec.chamfer_mm * 1e-3 + 0.2e-3 + faces_above_tip_m(spec)
    return np.linspace(first, spec.insertion_depth_mm * 1e-3 - 0.5e-3, 10)


def clearance_shifts_m(spec) -> list[tuple[float, float]]:
    """Centred, and shifted by half the gap in +-x and +-y."""
    gap_m = spec.gap_mm * 1e-3
    return [(0.0, 0.0)] + [(sx * gap_m / 2, sy * gap_m / 2) for sx, sy in ((1, 0), (-1, 0), (0, 1), (0, -1))]



def nominal_target_pose(env: InsertionEnv) -> np.ndarray:
    """T_b^t of the train split's (fixed) target."""
    from insertbench.env import TARGET_NOMINAL_XY
    from insertbench.geometry import fixture_height

    return se3.make_pose(np.eye(3), (*TARGET_NOMINAL_XY, fixture_height(env.task_spec)))


def aligned(depth_m: float, x_m: float = 0.0, y_m: float = 0.0) -> np.ndarray:
    """T_t^s of an aligned part whose tip is ``depth_m`` below the entry plane."""
    return se3.make_pose(np.eye(3), (x_m, y_m, -depth_m))


def clearance_distances(env: InsertionEnv, T_target_source: np.ndarray) -> np.ndarray:
    """Signed distances (m) from the part's geoms to each fixture geom, part placed
    kinematically at ``T_target_source`` (target at its nominal pose)."""
    m, d, ids = env.model, env.data, env.ids
    T_b_t = nominal_target_pose(env)
    T_b_s = T_b_t @ T_target_source
    set_part_poses(d, ids, T_b_t, T_b_s)
    mujoco.mj_kinematics(m, d)
    return np.array([[mujoco.mj_geomDistance(m, d, int(gs), int(gt), DISTMAX_M, None)
                      for gt in ids.target_geoms] for gs in ids.source_geoms])


@dataclass
class PushResult:
    """Per control step: the source pose in the target frame and the monitor's readings."""

    T_target_source: list = field(default_factory=list)
    bore_penetration_m: list = field(default_factory=list)
    max_penetration_m: float = 0.0
    physics_valid: bool = True
    terminated: bool = False
    failure_class: str | None = None
    hold_command: np.ndarray | None = None  # pose9 command that held the part at the start

    @property
    def depth_m(self) -> np.ndarray:
        return np.array([-T[2, 3] for T in self.T_target_source])


def push(env: InsertionEnv, T_target_source: np.ndarray, force_target_frame, duration_s: float,
         servo: str = "follow", ramp_s: float = 0.5, result: PushResult | None = None,
         start: bool = True, at_point_source=None, follow_speed_m_s: float = 0.01,
         on_step: Callable[[int, dict], None] | None = None) -> PushResult:
    """Hold the part at ``T_target_source`` (if ``start``), then push its centre of mass with
    ``force_target_frame`` (N, target axes) for ``duration_s`` of simulated time.

    ``servo="follow"``: the command keeps the lateral position and orientation that held
    the part, and its height along the target's z axis follows the hand's measured height
    but descends no faster than ``follow_speed_m_s``: the servos hold the part laterally as
    in an episode, and axially they only brake a part the push would drive in faster than
    an expert descends (a free gravity-compensated arm pushed down moves sideways as well,
    and a fast one bangs the part against the bore walls). A part that is held up feels
    the push alone. ``servo="frozen"``: the arm keeps the command that held the part
    at ``T_target_source``. The force is ramped in over ``ramp_s`` (a step load is an
    impact, not a push). ``on_step(k, info)``, if given, is called after control step k,
    with the contacts of that step still in ``env.data`` (a probe reads them there).
    """
    if servo not in ("follow", "frozen"):
        raise ValueError(f"servo must be 'follow' or 'frozen', got {servo!r}")
    if start:
        T_b_t = nominal_target_pose(env)
        env.place(T_b_t, T_target_source, se3.inverse(env.T_source_ee_nominal))
    result = result or PushResult()
    obs, info = env.observe()
    if start or result.hold_command is None:
        result.hold_command = se3.pose_to_pose9(env.commanded_ee_pose())
    held = se3.pose9_to_pose(result.hold_command)
    R_b_t = info["T_base_target"][:3, :3]
    force_b = R_b_t @ np.asarray(force_target_frame, dtype=float)
    z_t = R_b_t[:, 2]
    lever_b = np.zeros(3)
    if at_point_source is not None:
        T_b_s = info["T_base_source"]
        point_b = T_b_s[:3, :3] @ np.asarray(at_point_source, float) + T_b_s[:3, 3]
        lever_b = point_b - env.data.xipos[env.ids.source_body]
    dt = env.physics.control_dt_s
    height = 0.0  # of the command along z_t, relative to the holding command
    n_steps = int(round(duration_s / dt))
    ramp_steps = max(1, int(round(ramp_s / dt)))
    # Pushing on past a success (below): success must not end the episode meanwhile.
    terminate_on_success = env.terminate_on_success
    env.terminate_on_success = False
    try:
        for k in range(n_steps):
            f = force_b * min(1.0, (k + 1) / ramp_steps)
            env.data.xfrc_applied[env.ids.source_body, :3] = f
            env.data.xfrc_applied[env.ids.source_body, 3:] = np.cross(lever_b, f)
            command = held.copy()
            if servo == "follow":
                current = np.dot(info["T_base_ee"][:3, 3] - held[:3, 3], z_t)
                height = max(current, height - follow_speed_m_s * dt)
                command[:3, 3] += z_t * height
            action = se3.pose_to_pose9(command)
            obs, _, terminated, _, info = env.step(action)
            T_t_s = se3.inverse(info["T_base_target"]) @ info["T_base_source"]
            result.T_target_source.append(T_t_s)
            result.bore_penetration_m.append(env.monitor.last_bore_penetration_m)
            if on_step is not None:
                on_step(k, info)
            # Keep pushing after a success (a seated part is what some checks want);
            # stop only when the episode ended for a physical reason.
            if terminated and not info["is_success"]:
                result.terminated, result.failure_class = True, info["failure_class"]
                break
    finally:
        env.data.xfrc_applied[env.ids.source_body] = 0.0
        env.terminate_on_success = terminate_on_success
    result.max_penetration_m = env.monitor.max_penetration_m
    result.physics_valid = env.monitor.physics_valid
    return result


# Depths of the lateral-play check, as fractions of d_nom.
LATERAL_PLAY_DEPTH_FRACTIONS = (0.6, 0.8, 0.95)


@dataclass(frozen=True)
class LateralPlay:
    play_m: float  # position difference along the axis between the +force and -force pushes
    steady_penetration_m: float  # deeper of the two steady bore penetrations
    physics_valid: bool


def lateral_play(env: InsertionEnv, depth_m: float, axis: int, force_n: float = 1.0) -> LateralPlay:
    """Servo frozen at an aligned pose ``depth_m`` deep: push +force along target axis
    ``axis`` (0 = x, 1 = y) for 1 s, then -force for 1 s, and measure how far the pushed
    point of the part moved.

    The force acts at the source origin (the tip), which is the compliance module's centre
    (through ``xfrc_applied`` at the centre of mass plus the matching torque): pushed
    elsewhere, a part in a loose bore tilts about that centre instead of sliding."""
    force = np.zeros(3)
    force[axis] = force_n
    point = np.zeros(3)
    where = np.append(point, 1.0)
    result = push(env, aligned(depth_m), force, 1.0, servo="frozen", at_point_source=point)
    plus, pen_plus = (result.T_target_source[-1] @ where)[axis], result.bore_penetration_m[-1]
    result = push(env, None, -force, 1.0, servo="frozen", result=result, start=False, at_point_source=point)
    minus, pen_minus = (result.T_target_source[-1] @ where)[axis], result.bore_penetration_m[-1]
    return LateralPlay(plus - minus, max(pen_plus, pen_minus), result.physics_valid)
