"""Cost of an observation per task (prints numbers; no pass/fail): the perception step
(ray-cast visibility every few steps, estimator noise, calibration, repeatability) and the
observation dict (with obs_mode ``pose``, ``pose+rgbd`` at 96/160/320 px, ``pose+pointcloud``,
``images`` and ``images+depth``: the front and wrist frames at 128 x 96, ACT's input),
against a whole control step.

    python benchmarks/bench_obs.py [--steps 90] [--tasks USBC-v1,...] [--modes pose,images,...]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported

import gymnasium as gym  # noqa: E402

import insertbench  # noqa: F401,E402
from insertbench.tasks import resolve_tasks  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=90)
    parser.add_argument("--tasks", default="all", help="'all', or comma-separated ids without 'InsertBench/'")
    parser.add_argument("--modes", default=None, help="comma-separated obs modes (default: every row)")
    args = parser.parse_args()
    print(f"{'task':34s} {'mode':22s} {'perceive ms':>11s} {'obs ms':>7s} {'step ms':>8s} {'share':>6s}")
    modes = [("none", "pose", 96), ("foundationpose", "pose", 96), ("foundationpose", "pose+rgbd", 96),
             ("foundationpose", "pose+rgbd", 160), ("foundationpose", "pose+rgbd", 320),
             ("foundationpose", "pose+pointcloud", 96), ("foundationpose", "images", 96),
             ("foundationpose", "images+depth", 96)]
    if args.modes is not None:
        modes = [row for row in modes if row[1] in args.modes.split(",")]
    for env_id in resolve_tasks(args.tasks):
        for profile, mode, size in modes:
            env = gym.make(env_id, pose_noise=profile, obs_mode=mode, crop_size=size).unwrapped
            obs, _ = env.reset(seed=0)
            hold = obs["ee_pose"]
            t_step = t_perceive = t_obs = 0.0
            for _ in range(args.steps):
                t0 = time.perf_counter()
                env.step(hold)
                t_step += time.perf_counter() - t0
                state = env._true_state()
                t0 = time.perf_counter()
                env._perceive(state)
                t_perceive += time.perf_counter() - t0
                t0 = time.perf_counter()
                env._observation(state)
                t_obs += time.perf_counter() - t0
            n = args.steps
            label = f"{profile[:4]} {mode}" + (f" {size}" if "rgbd" in mode else "")
            label += " {}x{}".format(*env.image_size) if mode.startswith("images") else ""
            print(f"{env_id:34s} {label:22s} {t_perceive / n * 1e3:11.3f} {t_obs / n * 1e3:7.3f} "
                  f"{t_step / n * 1e3:8.2f} {(t_perceive + t_obs) / t_step:6.1%}")


if __name__ == "__main__":
    main()
