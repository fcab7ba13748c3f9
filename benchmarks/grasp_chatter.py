"""Is the grasp chattering? Per episode of ``scripted`` or ``pose-servo`` on the harness's public
seeds: the share of physics substeps in which both finger pads are at their friction limit,
and how fast the part spins about the approach axis relative to the hand meanwhile
(prints numbers; no pass/fail).

A part held still between two pads needs no friction at either. Both pads at the limit
with the part spinning back and forth is a limit cycle of the pad contacts: the pads'
friction then couples the spin, and holds the part against nothing else. At v1's four
steps per contact time constant one such cycle repeats every 7 substeps (MetalPart
0.08 mm); ``--max-timestep-ms`` reruns the episodes at a finer step (the contacts' time
constant stays the task's), to tell the integrator's part from the load's.

The episode runs through the harness's loop with the env the harness makes; every control
step's substeps are stepped again on a copy to read the contacts after each, so an episode
costs about twice its evaluation time. CPU seconds per simulated second are those of the
whole (doubled) run: compare them between step sizes, not with evaluations.

    python benchmarks/grasp_chatter.py --policy pose-servo --task MetalPart-0.08mm-v1 --indices 0,3
    python benchmarks/grasp_chatter.py --policy scripted --task MetalPart-0.01mm-v1 --indices 0 \\
        --max-timestep-ms 0.015625
"""

from __future__ import annotations

import argparse
import copy
import json
import time

import mujoco
import numpy as np

import insertbench  # noqa: F401  (registers the ids)
from insertbench.harness.episode import EpisodeJob, run_episode
from insertbench.harness.protocol import is_privileged, make_env
from insertbench.harness.reference import EXPERT_REFERENCES

AT_LIMIT = 0.99  # |tangential| >= this x friction x normal: the contact slides
PADS = ("left_pad", "right_pad")


class _Substeps:
    """Wraps the env's contact monitor: after each control step, its substeps again on a copy,
    with both pads' friction use and the part's spin relative to the hand after each."""

    def __init__(self, env):
        u = env.unwrapped
        self.ids, self.monitor, self.step = u.ids, u.monitor, u.monitor.step
        self.pads = {u.model.geom(name).id for name in PADS}
        self.part = set(u.ids.source_geoms.tolist())
        self.hand = u.model.site_bodyid[u.ids.ee_site]
        self.both_at_limit, self.spin = [], []
        self.monitor.step = self._step

    def _step(self, m, d, nstep):
        dd = copy.copy(d)
        self.step(m, d, nstep)
        for _ in range(nstep):
            mujoco.mj_step(m, dd)
            self.both_at_limit.append(self._pads_at_limit(m, dd) == self.pads)
            self.spin.append(self._spin(m, dd))

    def _pads_at_limit(self, m, d) -> set[int]:
        """The pads with a contact on the part at its friction limit."""
        f, out = np.zeros(6), set()
        for i in range(d.ncon):
            c = d.contact[i]
            pair = {int(c.geom1), int(c.geom2)}
            pad = pair.intersection(self.pads) - out
            if pad and pair & self.part:
                mujoco.mj_contactForce(m, d, i, f)
                if f[0] > 0 and np.hypot(f[1], f[2]) >= AT_LIMIT * c.friction[0] * f[0]:
                    out |= pad
        return out

    def _spin(self, m, d) -> float:
        """|angular velocity of the part minus the hand's| about the approach axis (rad/s)."""
        v_part, v_hand = np.zeros(6), np.zeros(6)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, self.ids.source_body, v_part, 0)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, self.hand, v_hand, 0)
        approach = d.site_xmat[self.ids.ee_site].reshape(3, 3)[:, 2]
        return abs(float((v_part[:3] - v_hand[:3]) @ approach))


def measure(policy_name: str, env_id: str, split: str, index: int, max_timestep_s: float | None) -> dict:
    policy = EXPERT_REFERENCES[policy_name]()
    env = make_env(env_id, policy, **({} if max_timestep_s is None else {"max_timestep_s": max_timestep_s}))
    probe = _Substeps(env)
    t = time.process_time()
    try:
        rec = run_episode(env, policy, EpisodeJob.of(env_id, split, index), policy.observations,
                          is_privileged(policy))
    finally:
        env.close()
    cpu = time.process_time() - t
    both, spin = np.array(probe.both_at_limit), np.array(probe.spin)
    return {"policy": policy_name, "task": env_id, "split": split, "index": index,
            "timestep_ms": env.unwrapped.model.opt.timestep * 1e3, "success": rec["success"],
            "failure_class": rec["failure_class"], "grasp_slip_mm": round(rec["grasp_slip_mm"], 3),
            "substeps": int(both.size), "both_pads_at_limit": round(float(both.mean()), 4),
            "spin_p50_at_limit_rad_s": round(float(np.median(spin[both])), 3) if both.any() else 0.0,
            "spin_p50_otherwise_rad_s": round(float(np.median(spin[~both])), 3) if (~both).any() else 0.0,
            "sim_s_per_cpu_s_doubled": round(rec["sim_time_s"] / cpu, 3)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", default="pose-servo", choices=sorted(EXPERT_REFERENCES))
    parser.add_argument("--task", default="MetalPart-0.08mm-v1")
    parser.add_argument("--indices", default="0", help="comma-separated episode indices of the split's public seeds")
    parser.add_argument("--split", default="id")
    parser.add_argument("--max-timestep-ms", type=float, default=None,
                        help="a finer physics step than the task's (the contact time constant stays)")
    args = parser.parse_args()
    indices = [int(i) for i in args.indices.split(",")]
    if args.max_timestep_ms is not None and not args.max_timestep_ms > 0:
        parser.error(f"--max-timestep-ms must be positive, got {args.max_timestep_ms}")
    env_id = f"InsertBench/{args.task.removeprefix('InsertBench/')}"
    dt = None if args.max_timestep_ms is None else args.max_timestep_ms * 1e-3
    for index in indices:
        print(json.dumps(measure(args.policy, env_id, args.split, index, dt)), flush=True)


if __name__ == "__main__":
    main()
