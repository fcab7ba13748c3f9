"""Trace of one episode of ``scripted`` or ``pose-servo`` on the harness's public seeds,
control step by control step: the expert's phase and stall clock, the part's tip depth,
tilt and lateral error (target frame, true), the grasp slip, the hand's error from its
command, and the part's contacts with the fixture after the step's last substep (each with
its point and normal in the target frame and its normal force), one JSON line per step.
The episode runs through the harness's own loop (insertbench.harness.episode.run_episode)
with the env made as the harness makes it for the policy, so its last line, the harness's
record, equals that episode's record in an evaluation's results (``wall_s`` aside).

``--steps-per-tau`` sets the physics steps per mating-contact time constant (the time
constant itself is the task's either way): 4 is v1's default; 2 reproduces the step
before the change of 2026-12-17 (docs/physics.md, Tasks v1 constants), which the env
refuses through ``max_timestep_s`` because the physics contract is measured at the default.

    python benchmarks/jam_trace.py --task MetalPart-0.01mm-v1 --index 3 --steps-per-tau 2 > trace.jsonl
    python benchmarks/jam_trace.py --policy pose-servo --task MetalPart-0.03mm-v1 --index 1 > trace.jsonl
"""

from __future__ import annotations

import argparse
import json

import gymnasium as gym
import mujoco
import numpy as np

import insertbench  # noqa: F401  (registers the ids)
from insertbench import se3
from insertbench.harness.episode import EpisodeJob, run_episode
from insertbench.harness.protocol import check_policy, is_privileged, make_env
from insertbench.harness.reference import EXPERT_REFERENCES as POLICIES
from insertbench.sim import physics


def fixture_contacts(u) -> list[dict]:
    """The part's contacts with the fixture: point and normal (target frame, mm / unit),
    normal force (N), penetration (um), geom names."""
    m, d, ids = u.model, u.data, u.ids
    src, tgt = set(ids.source_geoms.tolist()), set(ids.target_geoms.tolist())
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, d.mocap_quat[ids.target_mocap])
    R_b_t, p_b_t = R.reshape(3, 3), d.mocap_pos[ids.target_mocap]
    f6, out = np.zeros(6), []
    for i in range(d.ncon):
        c = d.contact[i]
        if not ({c.geom1, c.geom2} & src and {c.geom1, c.geom2} & tgt):
            continue
        mujoco.mj_contactForce(m, d, i, f6)
        normal = c.frame[:3] if c.geom2 in src else -c.frame[:3]  # pointing onto the part
        out.append({"p_mm": np.round(R_b_t.T @ (c.pos - p_b_t) * 1e3, 3).tolist(),
                    "n": np.round(R_b_t.T @ normal, 3).tolist(), "f_n": round(float(f6[0]), 2),
                    "pen_um": round(float(-c.dist) * 1e6, 2),
                    "geoms": [m.geom(c.geom1).name, m.geom(c.geom2).name]})
    return out


class _Tracer(gym.Wrapper):
    """Hands ``emit`` a row after every step of the episode the harness runs through it."""

    def __init__(self, env, policy, emit):
        super().__init__(env)
        self.policy, self.emit, self.steps = policy, emit, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        self.emit(_row(self.env.unwrapped, self.policy, self.steps, info))
        return obs, reward, terminated, truncated, info


def _row(u, policy, step: int, info: dict) -> dict:
    expert = getattr(policy, "_expert", None) or policy._servo  # ScriptedPolicy's, PoseServoPolicy's
    T_t_s = se3.inverse(info["T_base_target"]) @ info["T_base_source"]
    dT = se3.inverse(u.commanded_ee_pose()) @ info["T_base_ee"]
    row = {"step": step, "t": round(info["sim_time_s"], 4), "phase": expert.phase, "retries": expert.retries,
           "stall_s": round(expert._since_progress, 3), "depth_mm": round(info["insertion_depth_mm"], 4),
           "tilt_deg": round(info["tilt_deg"], 4), "lateral_mm": round(info["lateral_error_mm"], 4),
           "tip_xy_mm": np.round(T_t_s[:2, 3] * 1e3, 4).tolist(),
           "tilt_vec_deg": np.round(np.rad2deg(se3.log_so3(T_t_s[:3, :3])), 4).tolist(),
           "slip_mm": round(info["grasp_slip_mm"], 4), "slip_deg": round(info["grasp_slip_deg"], 3),
           "hand_err_mm": round(float(np.linalg.norm(dT[:3, 3]) * 1e3), 3),
           "hand_err_deg": round(float(np.rad2deg(se3.rotation_angle(dT[:3, :3]))), 3),
           "offset_mm": np.round(expert._offset_p * 1e3, 3).tolist(),
           "offset_deg": np.round(np.rad2deg(expert._offset_r), 3).tolist(),
           "wall_um": round(info["max_wall_penetration_um"], 2)}
    if info["insertion_depth_mm"] > -0.05:
        row["contacts"] = fixture_contacts(u)
    return row


def trace(env_id: str, index: int, split: str, policy_name: str = "scripted", emit=lambda row: None) -> dict:
    """Run the episode, ``emit``-ting a header, one row per step and the harness's record."""
    policy = POLICIES[policy_name]()
    observations = check_policy(policy)
    env = make_env(env_id, policy)  # as the harness's
    u = env.unwrapped
    job = EpisodeJob.of(env_id, split, index)
    emit({"task": env_id, "policy": policy_name, "index": index, "env_seed": job.seed,
          "timestep_s": u.physics.timestep_s, "n_substeps": u.physics.n_substeps,
          "solref": list(u.physics.mating_solref)})
    try:
        record = run_episode(_Tracer(env, policy, emit), policy, job, observations, is_privileged(policy))
    finally:
        env.close()
    emit({"end": True, **record})
    return record


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", default="scripted", choices=sorted(POLICIES))
    parser.add_argument("--task", default="MetalPart-0.01mm-v1")
    parser.add_argument("--index", type=int, default=3, help="episode index in the split's public seed list")
    parser.add_argument("--split", default="id")
    parser.add_argument("--steps-per-tau", type=int, default=physics.STEPS_PER_TIMECONST)
    args = parser.parse_args()
    if args.steps_per_tau < 2:
        raise SystemExit("MuJoCo clamps the contact time constant at two steps: --steps-per-tau >= 2")
    physics.STEPS_PER_TIMECONST = args.steps_per_tau  # read by default_max_timestep_s at make time
    trace(f"InsertBench/{args.task.removeprefix('InsertBench/')}", args.index, args.split, args.policy,
          lambda row: print(json.dumps(row), flush=True))


if __name__ == "__main__":
    main()
