"""Wall penetration under the largest force the arm can press with.

MuJoCo's contacts are soft: a part pressed into a bore wall sinks in by the force times
the contact's compliance (solref, solimp, the part's inverse inertia), where a real steel
part would deform by well under a micrometre and stay out. The wall rule (a bore-wall
penetration deeper than the per-side gap makes the episode ``physics_invalid``,
insertbench/sim/monitor.py) speaks about the clearance only if no force the arm can
produce sinks a part that deep in steady contact. The bounding force is the servos': the
largest force at the part's tip that keeps every joint torque within its actuator force
limit (``jnt_actfrcrange``, Menagerie's ViperX figures), through the arm's Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from insertbench.checks.contract import aligned, push
from insertbench.env import InsertionEnv
from insertbench.sim.scene import ARM_JOINTS

# Directions the arm presses the part in, in target axes: across the bore (both wall
# normals of each axis) and down into it.
PRESS_DIRECTIONS_T = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, -1]], dtype=float)


def servo_force_bound_n(env: InsertionEnv, direction_b) -> float:
    """The largest force along the unit vector ``direction_b`` (base frame) that the arm's
    servos can hold at the part's tip in the current configuration: the largest f with
    |(Jᵀ direction)_i| · f within joint i's actuator force limit for every arm joint."""
    m, d, ids = env.model, env.data, env.ids
    u = np.asarray(direction_b, dtype=float)
    if u.shape != (3,) or not np.isclose(np.linalg.norm(u), 1.0):
        raise ValueError(f"direction_b must be a unit 3-vector, got {direction_b!r}")
    limits = np.array([m.jnt_actfrcrange[m.joint(n).id] for n in ARM_JOINTS])
    limited = np.array([m.jnt_actfrclimited[m.joint(n).id] for n in ARM_JOINTS], dtype=bool)
    if not limited.all():
        raise ValueError("every arm joint needs an actuator force limit (actuatorfrcrange) for a bound")
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    jacp = np.zeros((3, m.nv))
    # The tip is the part's origin; the arm's joints move it through the gripper body.
    mujoco.mj_jac(m, d, jacp, None, d.xpos[ids.source_body], m.body("gripper").id)
    torque_per_newton = np.abs(jacp[:, ids.arm_dof].T @ u)
    limit = np.minimum(-limits[:, 0], limits[:, 1])
    with np.errstate(divide="ignore"):
        return float(np.min(np.where(torque_per_newton > 0, limit / torque_per_newton, np.inf)))


def largest_press_force_n(env: InsertionEnv) -> float:
    """The largest servo force bound over ``PRESS_DIRECTIONS_T`` at the env's current pose."""
    R_b_t = env.data.xmat[env.ids.target_body].reshape(3, 3)
    return max(servo_force_bound_n(env, R_b_t @ u) for u in PRESS_DIRECTIONS_T)


@dataclass(frozen=True)
class Pressed:
    steady_penetration_m: float  # bore penetration at the end of the hold
    max_wall_penetration_m: float  # the monitor's deepest wall penetration meanwhile
    physics_valid: bool


def pressed_penetration(env: InsertionEnv, force_n: float, axis: int, depth_fraction: float = 0.8,
                        ramp_s: float = 3.0, hold_s: float = 0.5) -> Pressed:
    """Servo frozen, an aligned part ``depth_fraction`` of d_nom deep resting against the
    +``axis`` wall (0 = x_t, 1 = y_t): push it into that wall at its tip with a force ramped
    to ``force_n`` over ``ramp_s`` (slowly: a load step is an impact, not a press), hold for
    ``hold_s``, and read the penetration."""
    if axis not in (0, 1):
        raise ValueError(f"axis must be 0 (x_t) or 1 (y_t), got {axis!r}")
    spec = env.task_spec
    offset = np.zeros(3)
    offset[axis] = 0.98 * spec.gap_mm * 1e-3  # just short of the wall
    force = np.zeros(3)
    force[axis] = force_n
    T_t_s = aligned(depth_fraction * spec.insertion_depth_mm * 1e-3, offset[0], offset[1])
    result = push(env, T_t_s, force, ramp_s + hold_s, servo="frozen", ramp_s=ramp_s, at_point_source=np.zeros(3))
    return Pressed(steady_penetration_m=result.bore_penetration_m[-1],
                   max_wall_penetration_m=env.monitor.max_wall_penetration_m, physics_valid=result.physics_valid)
