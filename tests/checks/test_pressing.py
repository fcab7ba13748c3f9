"""The wall rule's premise: no force the arm's servos can press with sinks a part as deep
as the per-side gap into a bore wall (insertbench/checks/pressing.py)."""

import gymnasium as gym
import numpy as np
import pytest

import insertbench  # noqa: F401  (registers the ids)
from insertbench import se3
from insertbench.checks.contract import aligned, nominal_target_pose
from insertbench.checks.pressing import largest_press_force_n, pressed_penetration, servo_force_bound_n
from insertbench.sim.scene import ARM_JOINTS


def _held_in_bore(env_id: str):
    env = gym.make(env_id).unwrapped
    spec = env.task_spec
    env.place(nominal_target_pose(env), aligned(0.8 * spec.insertion_depth_mm * 1e-3),
              se3.inverse(env.T_source_ee_nominal))
    return env


def test_servo_force_bound_saturates_exactly_one_joint():
    import mujoco

    env = _held_in_bore("InsertBench/MetalPart-0.08mm-v1")
    m, d, ids = env.model, env.data, env.ids
    u = np.array([0.6, -0.8, 0.0])
    f = servo_force_bound_n(env, u)
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jacp, None, d.xpos[ids.source_body], m.body("gripper").id)
    torque = jacp[:, ids.arm_dof].T @ (u * f)
    limit = np.array([m.jnt_actfrcrange[m.joint(n).id, 1] for n in ARM_JOINTS])
    ratio = np.abs(torque) / limit
    assert ratio.max() == pytest.approx(1.0, rel=1e-12)
    assert np.sum(ratio > 1 - 1e-9) == 1
    # The servos of a ViperX-class arm press with tens to hundreds of newtons at the tip.
    assert 20.0 < largest_press_force_n(env) < 2000.0
    with pytest.raises(ValueError, match="unit"):
        servo_force_bound_n(env, [1.0, 1.0, 0.0])


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ["InsertBench/MetalPart-0.08mm-v1", "InsertBench/MetalPart-0.03mm-v1",
                                    "InsertBench/MetalPart-0.01mm-v1", "InsertBench/USBC-v1"])
@pytest.mark.parametrize("axis", [0, 1])
def test_the_servos_largest_press_sinks_a_part_less_than_the_gap(env_id, axis):
    env = _held_in_bore(env_id)
    force = largest_press_force_n(env)
    pressed = pressed_penetration(env, force, axis)
    gap_m = env.task_spec.gap_mm * 1e-3
    assert pressed.steady_penetration_m < gap_m, (force, pressed)
    assert pressed.max_wall_penetration_m < gap_m, (force, pressed)
    assert pressed.physics_valid
