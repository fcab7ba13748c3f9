"""The Ray backend against the local process pool: the same episodes (public seeds) with the
same number of workers on each, wall-clock from the call to the results (worker / actor
start-up included; Ray's own start-up, ``ray.init``, reported apart), and whether the
records are identical apart from their timings.

    python benchmarks/bench_backends.py --policy scripted --tasks Plug,USBC --episodes 4 --workers 2

The speed-up on one machine is below 1 when Ray's actors cost more to start and schedule
than the pool's processes; it is a cluster that makes Ray pay (more CPUs than one machine).
The load average is printed before and after: on a shared machine the numbers are noisy.
"""

from __future__ import annotations

import argparse
import os
import time

from insertbench.harness.episode import TIMING_FIELDS
from insertbench.harness.runner import EvalConfig, evaluate
from insertbench.tasks import resolve_tasks


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default="scripted")
    ap.add_argument("--tasks", default="Plug,USBC")
    ap.add_argument("--splits", default="id")
    ap.add_argument("--episodes", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--max-steps", type=int, default=None)
    args = ap.parse_args()
    config = EvalConfig(policy=args.policy, tasks=tuple(resolve_tasks(args.tasks)), splits=tuple(args.splits.split(",")),
                        episodes=args.episodes, workers=args.workers, max_steps=args.max_steps, progress=False)
    print(f"load average before: {os.getloadavg()[0]:.1f}")
    t0 = time.perf_counter()
    local = evaluate(config)
    t_local = time.perf_counter() - t0
    from insertbench.harness.ray_backend import RayBackend

    t0 = time.perf_counter()
    backend = RayBackend(args.workers)
    t_init = time.perf_counter() - t0
    t0 = time.perf_counter()
    on_ray = evaluate(config, backend=backend)
    t_ray = time.perf_counter() - t0
    backend.close()
    same = [{k: v for k, v in e.items() if k not in TIMING_FIELDS} for e in local["episodes"]] == \
           [{k: v for k, v in e.items() if k not in TIMING_FIELDS} for e in on_ray["episodes"]]
    n = len(local["episodes"])
    print(f"{n} episodes, {args.workers} workers: local pool {t_local:.1f} s, Ray {t_ray:.1f} s "
          f"(+ ray.init {t_init:.1f} s); speed-up of Ray {t_local / t_ray:.2f}x "
          f"({t_local / (t_ray + t_init):.2f}x with ray.init); records identical: {same}")
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
