"""Environment speed per task, and vector envs' steps per second (prints numbers; no pass/fail).

For each task: one scripted-expert episode (split id, seed 0) through the env's step, then
the same control sequence replayed on the bare model with one ``mj_step(m, d, n)`` per
control step (no IK, no observation, no per-substep contact monitor). Reported:
- raw mj_step rate (steps/s) and raw simulated seconds per wall second,
- env control steps/s and simulated seconds per wall second,
- env/raw: wall time per simulated second, env over raw (target <= 1.3),
- the step's serial share: ms per step in Python (``begin_step``, the monitor's ``prepare``
  and ``fold_simulated``, ``end_step``) and in MuJoCo's substeps (the monitor's ``simulate``),
  what a vector env's threads cannot overlap and what they can.

With ``--vector 1,2,4,8``: for the first task, env steps per second (N envs x steps / wall
time inside ``step``, autoresets included; the scripted experts' time excluded) of a single
env, then for each N of the native vector env (``vectorization_mode="vector_entry_point"``,
one physics thread per env up to the CPUs), ``SyncVectorEnv`` and ``AsyncVectorEnv``
(spawned workers), back to back in one run on the same seeds and actions (every mode runs
the same episodes). Targets: native >= 1.6x a single env at N = 2 (2 threads), and faster
than async at every N. The load average is printed before and after each N, and the CPU
ms per env step of each mode (on a loaded machine, where more threads or processes take a
larger share of the CPUs, the CPU cost compares the modes better than their speed).

    python benchmarks/bench_env.py [--tasks all] [--seed 0] [--pose-noise none] [--max-timestep-ms 0.5]
    python benchmarks/bench_env.py --tasks MetalPart-0.28mm-v1 --pose-noise foundationpose \\
        --vector 1,2,4,8 --vector-steps 150
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import mujoco
import numpy as np

from insertbench.tasks import resolve_tasks
from insertbench.expert import ScriptedExpert


def bench(env_id: str, seed: int, pose_noise: str, max_timestep_ms: float | None = None) -> dict:
    kwargs = {} if max_timestep_ms is None else {"max_timestep_s": max_timestep_ms * 1e-3}
    env = gym.make(env_id, split="id", pose_noise=pose_noise, **kwargs).unwrapped
    m, d = env.model, env.data
    n = env.physics.n_substeps
    _, info = env.reset(seed=seed)
    expert = ScriptedExpert(env.control_hz)
    ctrls, wall_python, wall_physics = [], 0.0, 0.0
    while True:
        action = expert.act(info)
        t0 = time.perf_counter()
        env.begin_step(action)  # env.step's phases, timed apart
        env.monitor.prepare(m, d, n)
        t1 = time.perf_counter()
        env.monitor.simulate()
        t2 = time.perf_counter()
        env.monitor.fold_simulated()
        _, _, terminated, truncated, info = env.end_step()
        wall_python += (t1 - t0) + (time.perf_counter() - t2)
        wall_physics += t2 - t1
        ctrls.append(d.ctrl.copy())
        if terminated or truncated:
            break
    wall_env = wall_python + wall_physics
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for ctrl in ctrls:
        d.ctrl[:] = ctrl
        mujoco.mj_step(m, d, n)
    wall_raw = time.perf_counter() - t0
    steps = len(ctrls)
    sim_s = steps * env.physics.control_dt_s
    return {
        "task": env_id, "timestep_ms": env.physics.timestep_s * 1e3, "substeps": n, "steps": steps,
        "success": info["is_success"], "raw_steps_per_s": steps * n / wall_raw,
        "raw_us_per_step": wall_raw / (steps * n) * 1e6, "raw_sim_rate": sim_s / wall_raw,
        "env_steps_per_s": steps / wall_env, "env_sim_rate": sim_s / wall_env, "env_over_raw": wall_env / wall_raw,
        "python_ms": wall_python / steps * 1e3, "physics_ms": wall_physics / steps * 1e3,
    }


def env_info(infos: dict, i: int) -> dict:
    """Env ``i``'s info from a vector env's batched infos."""
    return {k: v[i] for k, v in infos.items() if not k.startswith("_")}


def vector_steps_per_s(envs, n: int, steps: int, seed: int, control_hz: float) -> tuple[float, float]:
    """Env steps per second of ``envs`` (a vector env of ``n``) driven by one scripted expert
    per env for ``steps`` control steps, and CPU ms per env step (this process's threads and
    any worker processes); only what happens inside ``envs.step`` counts."""
    _, infos = envs.reset(seed=[seed + i for i in range(n)])
    experts = [ScriptedExpert(control_hz) for _ in range(n)]
    ended, wall, cpu = np.zeros(n, dtype=bool), 0.0, -workers_cpu_s(envs)
    for _ in range(steps):
        # An env that ended is reset by this step (Gymnasium's next-step autoreset): its action is unused.
        actions = np.stack([np.zeros(9) if ended[i] else experts[i].act(env_info(infos, i)) for i in range(n)])
        t0, c0 = time.perf_counter(), time.process_time()
        _, _, terminated, truncated, infos = envs.step(actions)
        wall += time.perf_counter() - t0
        cpu += time.process_time() - c0
        for i in np.flatnonzero(ended):
            experts[i] = ScriptedExpert(control_hz)  # for the episode this step began
        ended = terminated | truncated
    cpu += workers_cpu_s(envs)  # the workers wait (no CPU) while the experts run
    return n * steps / wall, cpu / (n * steps) * 1e3


def workers_cpu_s(envs) -> float:
    """CPU seconds so far of an AsyncVectorEnv's worker processes (0 for the others; Linux /proc)."""
    total = 0.0
    for proc in getattr(envs.unwrapped, "processes", ()):
        with open(f"/proc/{proc.pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()  # from the third field (state) on
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime
    return total


def single_steps_per_s(env, steps: int, seed: int, control_hz: float) -> tuple[float, float]:
    """The same for one env made by ``gymnasium.make`` (reset on its own when an episode ends)."""
    _, info = env.reset(seed=seed)
    expert, wall, cpu = ScriptedExpert(control_hz), 0.0, 0.0
    for _ in range(steps):
        action = expert.act(info)
        t0, c0 = time.perf_counter(), time.process_time()
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            _, info = env.reset()
            expert = ScriptedExpert(control_hz)
        wall += time.perf_counter() - t0
        cpu += time.process_time() - c0
    return steps / wall, cpu / steps * 1e3


def bench_vectors(env_id: str, ns: list[int], steps: int, seed: int, pose_noise: str) -> None:
    kwargs = {"split": "id", "pose_noise": pose_noise}
    single = gym.make(env_id, **kwargs)
    hz = single.unwrapped.control_hz
    modes = {"native": {"vectorization_mode": "vector_entry_point"}, "sync": {"vectorization_mode": "sync"},
             "async": {"vectorization_mode": "async", "vector_kwargs": {"context": "spawn"}}}
    print(f"\n{env_id}, pose noise {pose_noise}, {steps} control steps per env and setting, {os.cpu_count()} CPUs")
    load0 = os.getloadavg()[0]
    base, base_cpu = single_steps_per_s(single, steps, seed, hz)
    single.close()
    print(f"single env: {base:.1f} steps/s, {base_cpu:.1f} CPU ms per step "
          f"(load {load0:.2f}/{os.getloadavg()[0]:.2f})")
    print(f"{'N':>3s} {'native':>8s} {'sync':>8s} {'async':>8s} {'native/single':>13s} {'native/async':>12s} "
          f"{'threads':>7s} {'CPU ms/step native/sync/async':>30s}  load before/after")
    for n in ns:
        load0, rate, cpu, threads = os.getloadavg()[0], {}, {}, 0
        for mode, mode_kwargs in modes.items():
            envs = gym.make_vec(env_id, num_envs=n, **mode_kwargs, **kwargs)
            try:
                rate[mode], cpu[mode] = vector_steps_per_s(envs, n, steps, seed, hz)
                threads = envs.unwrapped.nthread if mode == "native" else threads
            finally:
                envs.close()
        print(f"{n:3d} {rate['native']:8.1f} {rate['sync']:8.1f} {rate['async']:8.1f} {rate['native'] / base:12.2f}x "
              f"{rate['native'] / rate['async']:11.2f}x {threads:7d} "
              f"{cpu['native']:12.1f}/{cpu['sync']:.1f}/{cpu['async']:.1f}  "
              f"{load0:.2f}/{os.getloadavg()[0]:.2f}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", default="all")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--pose-noise", default="none",
                        help="perception profile of the env ('none': the simulation alone; 'foundationpose': as registered)")
    parser.add_argument("--max-timestep-ms", type=float, default=None,
                        help="the env's max_timestep_s in ms (default: the task's own); to price a finer step")
    parser.add_argument("--vector", default=None, metavar="N,N,...",
                        help="env counts: compare vector envs on the first task instead of the per-task table")
    parser.add_argument("--vector-steps", type=int, default=150,
                        help="control steps per env and setting (150: 5 s at 30 Hz, past the free-space approach)")
    args = parser.parse_args()
    if args.vector:
        bench_vectors(resolve_tasks(args.tasks)[0], [int(n) for n in args.vector.split(",")], args.vector_steps,
                      args.seed, args.pose_noise)
        return
    print(f"{'task':34s} {'dt ms':>6s} {'raw us/step':>11s} {'raw sim-s/s':>11s} "
          f"{'env steps/s':>11s} {'env sim-s/s':>11s} {'env/raw':>7s} {'python ms':>9s} {'physics ms':>10s} "
          f"{'serial':>6s}")
    for env_id in resolve_tasks(args.tasks):
        r = bench(env_id, args.seed, args.pose_noise, args.max_timestep_ms)
        print(f"{r['task']:34s} {r['timestep_ms']:6.3f} {r['raw_us_per_step']:11.1f} {r['raw_sim_rate']:11.1f} "
              f"{r['env_steps_per_s']:11.0f} {r['env_sim_rate']:11.1f} {r['env_over_raw']:7.2f} {r['python_ms']:9.2f} "
              f"{r['physics_ms']:10.2f} {r['python_ms'] / (r['python_ms'] + r['physics_ms']):6.0%}"
              + ("" if r["success"] else "  (episode failed)"))


if __name__ == "__main__":
    main()
