"""What broke the wall rule: for each episode of a reference policy on the harness's public
seeds, its outcome and, at the first physics substep whose bore-wall penetration exceeds the
per-side gap (docs/physics.md, "Validity and penetration"), the state there: the deepest
geom pair and its depth against the gap, the part-fixture and part-pad contact forces, the
part's depth, tilt against the bore axis and angular rate (with how often its largest
component reversed over the last 12 substeps: every substep is the integrator's Nyquist
rate, not a motion of the parts), the grasp offset and the commanded against the reached
hand pose. The invalidating control step is replayed substep by substep from a copy of
the state it started from (``mujoco.rollout`` and ``mj_step`` agree bit for bit).

    python benchmarks/invalid_forensics.py --policy pose-servo --tasks MetalPart-0.08mm-v1 --episodes 10
    python benchmarks/invalid_forensics.py --policy pose-servo --tasks USBC-v1 --indices 23,32
    python benchmarks/invalid_forensics.py --policy pose-servo --tasks MetalPart-0.03mm-v1 --split ood --indices 36
"""

from __future__ import annotations

import argparse
import copy
import json

import mujoco
import numpy as np

import insertbench  # noqa: F401  (registers the ids)
from insertbench import se3
from insertbench.harness.episode import EpisodeJob, run_episode
from insertbench.harness.protocol import make_env
from insertbench.harness.reference import EXPERT_REFERENCES as POLICIES
from insertbench.tasks import resolve_tasks



def _depth_m(d: mujoco.MjData, ids) -> tuple[float, np.ndarray]:
    """The part's tip depth below the entry plane and T_t^s (the target is a mocap body)."""
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, d.mocap_quat[ids.target_mocap])
    T_b_t = se3.make_pose(R.reshape(3, 3), d.mocap_pos[ids.target_mocap])
    T_t_s = se3.inverse(T_b_t) @ se3.make_pose(d.xmat[ids.source_body].reshape(3, 3), d.xpos[ids.source_body])
    return -T_t_s[2, 3], T_t_s


def _contacts(m: mujoco.MjModel, d: mujoco.MjData, ids, pads: set[int]) -> dict:
    """Sum of normal forces part-fixture and part-pads, pad contact count, deepest pair."""
    src, tgt = set(ids.source_geoms.tolist()), set(ids.target_geoms.tolist())
    f6 = np.zeros(6)
    out = {"fixture_n": 0.0, "pads_n": 0.0, "pad_contacts": 0, "deepest": (0.0, None)}
    for i in range(d.ncon):
        c = d.contact[i]
        pair = {c.geom1, c.geom2}
        if not pair & src:
            continue
        mujoco.mj_contactForce(m, d, i, f6)
        if pair & tgt:
            out["fixture_n"] += f6[0]
            if -c.dist > out["deepest"][0]:
                out["deepest"] = (-c.dist, (m.geom(c.geom1).name, m.geom(c.geom2).name))
        elif pair & pads:
            out["pads_n"] += f6[0]
            out["pad_contacts"] += 1
    return out


def dissect(env, d_start: mujoco.MjData, nstep: int) -> dict:
    """Replay the control step that began at ``d_start`` up to its first wall violation."""
    u = env.unwrapped
    m, ids, mon = u.model, u.ids, u.monitor
    pads = {m.geom("left_pad").id, m.geom("right_pad").id}
    d = copy.copy(d_start)
    rates, fixture_n, pad_contacts = [], [], []
    for k in range(nstep):
        mujoco.mj_step(m, d)
        c = _contacts(m, d, ids, pads)
        rates.append(d.qvel[ids.source_dof + 3:ids.source_dof + 6].copy())  # body frame
        fixture_n.append(c["fixture_n"])
        pad_contacts.append(c["pad_contacts"])
        found, dist = d.sensordata[ids.bore_sensor:ids.bore_sensor + 2]
        wall = -dist if found > 0 else 0.0
        depth, T_t_s = _depth_m(d, ids)
        if depth > mon.chamfer_depth_m and wall > mon.wall_threshold_m:
            break
    last = np.array(rates[-12:])
    axis = int(np.argmax(np.abs(last).max(axis=0)))
    T_b_e = se3.make_pose(d.site_xmat[ids.ee_site].reshape(3, 3), d.site_xpos[ids.ee_site])
    T_e_s = se3.inverse(T_b_e) @ se3.make_pose(d.xmat[ids.source_body].reshape(3, 3), d.xpos[ids.source_body])
    T0 = u._episode.T_ee_source_grasp
    dT = se3.inverse(u.commanded_ee_pose()) @ T_b_e
    return {
        "substep": k, "wall_um": round(wall * 1e6, 1), "gap_um": round(mon.wall_threshold_m * 1e6, 1),
        "pair": c["deepest"][1], "fixture_n_now": round(c["fixture_n"], 1), "fixture_n_max": round(max(fixture_n), 1),
        "pads_n_now": round(c["pads_n"], 1), "pad_contacts_first_min_now": (pad_contacts[0], min(pad_contacts),
                                                                           pad_contacts[-1]),
        "tip_depth_mm": round(depth * 1e3, 3),
        "tilt_deg": round(float(np.rad2deg(se3.angle_between_z_axes(np.eye(3), T_t_s[:3, :3]))), 2),
        "rate_rad_s": round(float(np.abs(last).max()), 1), "rate_axis": "xyz"[axis],
        "rate_reversals_of_11": int((np.diff(np.sign(last[:, axis])) != 0).sum()),
        "grasp_offset_mm": round(float(np.linalg.norm(T_e_s[:3, 3] - T0[:3, 3]) * 1e3), 3),
        "grasp_rotation_deg": round(float(np.rad2deg(se3.rotation_angle(T0[:3, :3].T @ T_e_s[:3, :3]))), 2),
        "hand_error_mm": round(float(np.linalg.norm(dT[:3, 3]) * 1e3), 2),
        "hand_error_deg": round(float(np.rad2deg(se3.rotation_angle(dT[:3, :3]))), 2),
    }


def run(policy_name: str, env_id: str, index: int, env=None, split: str = "id") -> dict:
    policy = POLICIES[policy_name]()
    env = env or make_env(env_id, policy)
    mon = env.unwrapped.monitor
    found: dict = {}
    step = mon.step

    def watched(m, d, nstep):  # the monitor's step, dissected the first time it invalidates
        valid, start = mon.physics_valid, copy.copy(d)
        step(m, d, nstep)
        if valid and not mon.physics_valid and not found:
            found.update(dissect(env, start, nstep))

    mon.step = watched
    try:
        rec = run_episode(env, policy, EpisodeJob.of(env_id, split, index),
                          policy.observations, policy.privileged)
    finally:
        mon.step = step
    return {"task": env_id.removeprefix("InsertBench/"), "policy": policy_name, "split": split, "index": index,
            "failure_class": rec["failure_class"], "success": rec["success"], "sim_s": round(rec["sim_time_s"], 2),
            "final_depth_mm": rec["final_depth_mm"] and round(rec["final_depth_mm"], 3),
            "max_wall_um": round(rec["max_wall_penetration_um"], 1), "slip_mm": round(rec["grasp_slip_mm"], 3),
            "slip_deg": round(rec["grasp_slip_deg"], 2), **found}


def _indices(text: str) -> list[int]:
    """Comma-separated episode indices, each >= 0 (an argparse type)."""
    values = [int(v) for v in text.split(",")]
    if any(v < 0 for v in values):
        raise argparse.ArgumentTypeError(f"episode indices must be >= 0, got {text}")
    return values


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", choices=sorted(POLICIES), default="pose-servo")
    parser.add_argument("--tasks", default="MetalPart-0.08mm-v1")
    parser.add_argument("--split", default="id", choices=("id", "ood"))
    parser.add_argument("--episodes", type=int, default=10, help="episodes 0 .. n-1 of the split (the harness's public seeds)")
    parser.add_argument("--indices", type=_indices, default=None,
                        help="episode indices of the split instead, comma-separated (e.g. those an evaluation found invalid)")
    args = parser.parse_args()
    indices = args.indices if args.indices is not None else range(args.episodes)
    for env_id in resolve_tasks(args.tasks):
        policy = POLICIES[args.policy]()
        env = make_env(env_id, policy)
        for i in indices:
            print(json.dumps(run(args.policy, env_id, i, env, args.split)), flush=True)
        env.close()


if __name__ == "__main__":
    main()
