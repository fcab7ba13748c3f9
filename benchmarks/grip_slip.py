"""In-hand slip under the contract's entry push (check 14), traced: how far the part slides
in the grip, and the axial forces on it from the fixture and from the pads, with the pads'
contact count and normal force (prints numbers; no pass/fail).

The push is check 14's, through ``insertbench.checks.contract.push`` (10 N at the part's
centre of mass, ramped over 0.5 s; the command follows the hand down at no more than
10 mm/s; the push checks' hand, ``contract.PUSH_COMPLIANCE``, or ``--compliance`` a mode),
its contacts read after each control step (``on_step``). The grip holds 40 N of normal force at
friction 1, so a push of 10 N should not slide it: a slip that grows while the pads'
axial force stays under that capacity is the friction creeping, not the grip overloaded.

``--timeconst-ms`` replaces the mating contacts' time constant on the built model (every
``solref`` equal to the task's: part, fixture and pad geoms, the pad slip joints, the
fingers' coupling), with the timestep refined to a quarter of it where the task's is
coarser, to separate the contacts' stiffness from the step.

    python benchmarks/grip_slip.py --tasks MetalPart-0.08mm-v1,MetalPart-0.01mm-v1
    python benchmarks/grip_slip.py --tasks MetalPart-0.08mm-v1 --timeconst-ms 0.125
    python benchmarks/grip_slip.py --tasks MetalPart-0.01mm-v1 --compliance aloha
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import mujoco
import numpy as np

import insertbench  # noqa: F401  (registers the ids)
from insertbench import se3
from insertbench.checks import contract
from insertbench.sim.compliance import MODES
from insertbench.sim.physics import STEPS_PER_TIMECONST, default_max_timestep_s
from insertbench.tasks import make_spec, registered_ids, resolve_tasks

PUSH_N = 10.0  # check 14's push (tests/checks/test_contract.py)


def make_env(env_id: str, timeconst_s: float | None, compliance):
    """The push's env (``compliance``: a mode name or a Compliance), with the mating
    contacts' time constant replaced if asked."""
    kwargs = {}
    if timeconst_s is not None:
        spec = make_spec(**registered_ids()[env_id])
        kwargs["max_timestep_s"] = min(default_max_timestep_s(spec), timeconst_s / STEPS_PER_TIMECONST)
    env = gym.make(env_id, pose_noise="none", compliance=compliance, **kwargs).unwrapped
    if timeconst_s is not None:
        m, old = env.model, np.array(env.physics.mating_solref)
        for table in (m.geom_solref, m.dof_solref, m.eq_solref):
            table[np.all(np.isclose(table, old), axis=1)] = (timeconst_s, 1.0)
    return env


def trace(env_id: str, timeconst_s: float | None, compliance, duration_s: float, every_s: float) -> None:
    env = make_env(env_id, timeconst_s, compliance)
    m, d, ids = env.model, env.data, env.ids
    part, fixture = set(ids.source_geoms.tolist()), set(ids.target_geoms.tolist())
    pads = {m.geom(name).id for name in ("left_pad", "right_pad")}
    tau = timeconst_s or env.physics.mating_solref[0]
    print(f"{env_id}, {env.physics.compliance.name}: mating time constant {tau * 1e3:g} ms, "
          f"timestep {m.opt.timestep * 1e3:.5f} ms")
    print(f"{'t s':>5s} {'depth mm':>8s} {'slip um':>8s} {'Fz fixture N':>12s} {'Fz pads N':>9s} "
          f"{'pad contacts':>12s} {'pad normal N':>12s}")
    dt = env.physics.control_dt_s
    report_steps = max(1, round(every_s / dt))

    def report(k: int, info: dict) -> None:
        if (k + 1) % report_steps:
            return
        z_t = info["T_base_target"][:3, 2]  # the push's axis
        fz_fixture, fz_pads, n_pad, normal_pads = _part_forces(m, d, part, fixture, pads, z_t)
        depth = -(se3.inverse(info["T_base_target"]) @ info["T_base_source"])[2, 3]
        print(f"{(k + 1) * dt:5.2f} {depth * 1e3:8.3f} {info['grasp_offset_mm'] * 1e3:8.1f} {fz_fixture:12.2f} "
              f"{fz_pads:9.2f} {n_pad:12d} {normal_pads:12.1f}", flush=True)

    result = contract.push(env, contract.aligned(env.task_spec.chamfer_mm * 0.5e-3), (0.0, 0.0, -PUSH_N),
                           duration_s, on_step=report)
    if result.terminated:
        print(f"ended: {result.failure_class}")
    env.close()


def _part_forces(m, d, part: set, fixture: set, pads: set, z_t: np.ndarray):
    """Axial (z_t) force on the part from the fixture and from the pads, the pads' contact
    count and their summed normal force."""
    f6 = np.zeros(6)
    fz_fixture = fz_pads = normal_pads = 0.0
    n_pad = 0
    for i in range(d.ncon):
        c = d.contact[i]
        if (c.geom1 in part) == (c.geom2 in part):
            continue
        other = c.geom1 if c.geom2 in part else c.geom2
        mujoco.mj_contactForce(m, d, i, f6)
        # mj_contactForce: in the contact frame, the force geom1 exerts on geom2.
        on_part = (1.0 if c.geom2 in part else -1.0) * (c.frame.reshape(3, 3).T @ f6[:3])
        if other in fixture:
            fz_fixture += on_part @ z_t
        elif other in pads:
            fz_pads += on_part @ z_t
            normal_pads += f6[0]
            n_pad += 1
    return fz_fixture, fz_pads, n_pad, normal_pads


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", default="MetalPart-0.08mm-v1,MetalPart-0.01mm-v1")
    parser.add_argument("--timeconst-ms", type=float, default=None,
                        help="replace the mating contacts' time constant (ms) on the built model")
    parser.add_argument("--compliance", default=None, choices=sorted(MODES),
                        help="a compliance mode instead of the push checks' hand (contract.PUSH_COMPLIANCE)")
    parser.add_argument("--duration-s", type=float, default=1.2)
    parser.add_argument("--every-s", type=float, default=0.1, help="print interval")
    args = parser.parse_args()
    if args.timeconst_ms is not None and not args.timeconst_ms > 0:
        parser.error(f"--timeconst-ms must be positive, got {args.timeconst_ms}")
    for env_id in resolve_tasks(args.tasks):
        trace(env_id, None if args.timeconst_ms is None else args.timeconst_ms * 1e-3,
              args.compliance or contract.PUSH_COMPLIANCE, args.duration_s, args.every_s)


if __name__ == "__main__":
    main()
