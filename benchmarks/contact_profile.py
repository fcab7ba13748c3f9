"""Where a physics step's time goes, per task (prints numbers; no pass/fail).

One scripted-expert episode (split id, seed 0) is recorded; every recorded state is then
stepped again on its own, and each state's cost is the *minimum* over repeats of one
``mj_step``, of its constraint solver (MuJoCo's stage timer) and of one ``mj_collision``
(robust to other jobs on a shared machine). The states are split into "free" (the part's
tip above the entry plane) and "bore" (below). Reported per phase: step, collision and
solver microseconds, the solver's iterations per step, and simulated seconds per wall
second; in the bore, the candidate geom pairs that reach the narrow phase per step, by
geom-type pair (counted through ``mjcb_contactfilter``), and the collision time with each
of the part's colliding geoms switched off (``contype = conaffinity = 0``): what that
geom's pairs cost. The env perceives as the registered ids do (``--pose-noise
foundationpose``), so the arm carries the repeatability error (offset and wander) that
presses a part into the walls as in an evaluation; ``--pose-noise none`` profiles the
simulation alone, a smoother episode.

    python benchmarks/contact_profile.py [--tasks Plug-v1,USBC-v1] [--repeats 9] [--pose-noise none]
"""

from __future__ import annotations

import argparse
import collections
import time

import gymnasium as gym
import mujoco
import numpy as np

from insertbench.tasks import resolve_tasks
from insertbench.expert import ScriptedExpert

STATE = mujoco.mjtState.mjSTATE_INTEGRATION
TYPE_NAMES = {int(v): k.replace("mjGEOM_", "").lower() for k, v in mujoco.mjtGeom.__members__.items()}


def record(env, seed: int):
    """(state, ctrl, tip below the entry plane) after every control step of an expert episode."""
    m, d = env.model, env.data
    _, info = env.reset(seed=seed)
    expert = ScriptedExpert(env.control_hz)
    out = []
    while True:
        _, _, terminated, truncated, info = env.step(expert.act(info))
        state = np.empty(mujoco.mj_stateSize(m, STATE))
        mujoco.mj_getState(m, d, state, STATE)
        T = np.linalg.inv(info["T_base_target"]) @ info["T_base_source"]
        out.append((state, d.ctrl.copy(), T[2, 3] < 0.0))
        if terminated or truncated:
            return out, info["is_success"]


def min_costs(m, d, states, repeats: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per state: minimum wall time (s) of one mj_step, of its constraint solver (MuJoCo's
    stage timer) and of one mj_collision, and the solver's iterations in that step."""
    n = len(states)
    step, solver, col, iters = np.full(n, np.inf), np.full(n, np.inf), np.full(n, np.inf), np.zeros(n)
    constraint = d.timer[mujoco.mjtTimer.mjTIMER_CONSTRAINT]
    mujoco.set_mjcb_time(time.perf_counter)  # MuJoCo's stage timers read this clock
    try:
        for i, (state, ctrl, _) in enumerate(states):
            for _ in range(repeats):
                mujoco.mj_setState(m, d, state, STATE)
                d.ctrl[:] = ctrl
                before = constraint.duration
                t0 = time.perf_counter()
                mujoco.mj_step(m, d)
                t1 = time.perf_counter()
                solver[i], iters[i] = min(solver[i], constraint.duration - before), d.solver_niter[0]
                mujoco.mj_collision(m, d)
                t2 = time.perf_counter()
                step[i], col[i] = min(step[i], t1 - t0), min(col[i], t2 - t1)
    finally:
        mujoco.set_mjcb_time(None)
    return step, solver, col, iters


def candidate_pairs(m, d, states) -> dict[str, float]:
    """Geom pairs per state that pass the bounding-volume tests, by geom-type pair."""
    counts = collections.Counter()

    def count(_m, _d, g1, g2):
        if (m.geom_contype[g1] & m.geom_conaffinity[g2]) or (m.geom_contype[g2] & m.geom_conaffinity[g1]):
            counts["-".join(sorted((TYPE_NAMES[m.geom_type[g1]], TYPE_NAMES[m.geom_type[g2]])))] += 1
            return 0
        return 1

    mujoco.set_mjcb_contactfilter(count)
    try:
        for state, _, _ in states:
            mujoco.mj_setState(m, d, state, STATE)
            mujoco.mj_fwdPosition(m, d)
    finally:
        mujoco.set_mjcb_contactfilter(None)
    return {k: v / len(states) for k, v in counts.most_common()}


def profile(env_id: str, seed: int, repeats: int, pose_noise: str) -> None:
    env = gym.make(env_id, split="id", pose_noise=pose_noise).unwrapped
    m, d = env.model, env.data
    states, success = record(env, seed)
    step, solver, col, iters = min_costs(m, d, states, repeats)
    bore = np.array([s[2] for s in states])
    dt = env.physics.timestep_s
    print(f"{env_id} (pose noise {pose_noise}): {len(states)} control steps, success {success}, whole episode "
          f"{dt / step.mean():.2f} sim-s/s")
    for label, mask in (("free", ~bore), ("bore", bore)):
        if mask.any():
            print(f"  {label}: {mask.sum():4d} states, step {step[mask].mean() * 1e6:6.1f} us, collision "
                  f"{col[mask].mean() * 1e6:6.1f} us, solver {solver[mask].mean() * 1e6:6.1f} us "
                  f"({iters[mask].mean():4.1f} iterations), {dt / step[mask].mean():5.2f} sim-s/s")
    in_bore = [s for s, b in zip(states, bore) if b]
    if not in_bore:
        return
    pairs = candidate_pairs(m, d, in_bore)
    print("  bore, candidate pairs per step: " + ", ".join(f"{k} {v:.1f}" for k, v in pairs.items()))
    base = col[bore].mean()
    contype, conaffinity = m.geom_contype.copy(), m.geom_conaffinity.copy()
    for g in env.ids.source_geoms:
        m.geom_contype[g] = m.geom_conaffinity[g] = 0
        without = min_costs(m, d, in_bore, repeats)[2]
        m.geom_contype[g], m.geom_conaffinity[g] = contype[g], conaffinity[g]
        print(f"  bore, collision without {m.geom(g).name:24s} ({TYPE_NAMES[m.geom_type[g]]:8s}): "
              f"{without.mean() * 1e6:6.1f} us ({(base - without.mean()) * 1e6:+6.1f} us its pairs)")
    env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", default="Plug-v1,USBC-v1")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--pose-noise", default="foundationpose",
                        help="perception profile of the env (default: as registered; 'none': the simulation alone)")
    args = parser.parse_args()
    for env_id in resolve_tasks(args.tasks):
        profile(env_id, args.seed, args.repeats, args.pose_noise)


if __name__ == "__main__":
    main()
