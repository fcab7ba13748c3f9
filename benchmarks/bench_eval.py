"""Evaluation throughput: episodes per minute for each worker count and batch size
(``--batch-size``, the batched policy protocol), wall-clock from the command to the results
(worker start-up included), and the projected duration of the full protocol (6 tasks x 2
splits x 100 episodes). Targets: 2 workers >= 1.8x one on an otherwise idle 2-core machine;
for PoseDP, the full protocol's projected time with batches at most half of B = 1's.

    python benchmarks/bench_eval.py --policies scripted --episodes 4 --workers 1,2
    python benchmarks/bench_eval.py --quick-model cpu --tasks Plug --splits id,ood --episodes 16 \\
        --workers 1,2 --batch-sizes 1,4,8,16 --max-steps 120
    python benchmarks/bench_eval.py --quick-model cpu --tasks MetalPart-0.08mm-v1 --episodes 16 \\
        --workers 1,2 --batch-sizes 1,8 --physics-threads 1,2 --max-steps 120 \\
        --policy-kwargs '{}' --policy-kwargs '{"backend": "onnx"}'

``--quick-model cpu|paper`` evaluates PoseDP of that size trained briefly (150 steps at
batch 32, as the tests' quick fit: chunks within about 6 mm and 3 deg) on one scripted demo
of the first task, written to a temporary checkpoint: a chunk costs what a fully trained
model's does (the cost does not depend on the weights), and its episodes move the part about
as a policy does (a freshly initialised model's random rotations drop it within a few steps).
With ``--max-steps`` the projection scales by steps: full protocol = 1200 episodes x the mean
steps per episode of ``--reference`` (a results file; default the leaderboard's PoseDP run)
/ the measured steps per second.

``--physics-threads`` (a list, or ``auto``: the harness's default) sets the threads each
worker steps its batch's physics on; a batch of one uses none, so B = 1 runs once. Each
``--policy-kwargs`` (repeatable) is a variant of every policy, run at every setting.

The same episodes (public seeds) run at every setting. Numbers depend on what else runs on
the machine: the load average is printed before and after each run, and the CPU seconds per
episode (harness + workers): constant across worker counts means the harness adds no
per-worker cost, and a speed-up below the worker count is CPU the machine did not have to give.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import tempfile
import time
from pathlib import Path

from insertbench.tasks import resolve_tasks
from insertbench.harness.runner import EvalConfig, evaluate

FULL_PROTOCOL_EPISODES = 6 * 2 * 100
REFERENCE = Path(__file__).resolve().parents[1] / "leaderboard" / "results" / "posedp.json"


def quick_checkpoint(size: str, env_id: str, folder: str) -> str:
    """A PoseDP checkpoint of ``size`` trained briefly on one scripted demo of ``env_id``."""
    import torch

    from insertbench.demos import DemoConfig, generate_demos
    from insertbench.policies.posedp.checkpoint import save_checkpoint
    from insertbench.policies.posedp.config import PoseDPConfig, TrainConfig
    from insertbench.policies.posedp.train import train

    torch.set_num_threads(1)  # as in the workers; on a loaded machine 2 threads can be many times slower
    demos = generate_demos(DemoConfig(env_id, n=1, seed=0, pose_noise="none", human_like=None)).demos
    fit = train(demos, PoseDPConfig.for_size(size), TrainConfig(steps=150, batch_size=32, lr=1e-3, seed=0),
                progress=False)
    print(f"PoseDP {size} trained for 150 steps in {fit.seconds:.0f} s", flush=True)
    return str(save_checkpoint(Path(folder) / f"posedp-{size}-quick.safetensors", fit.model, fit.normalizer))


def reference_steps(path: Path) -> float | None:
    """Mean control steps per episode of a full-protocol results file (None if absent)."""
    if not path.is_file():
        return None
    episodes = json.loads(path.read_text())["episodes"]
    return sum(e["steps"] for e in episodes) / len(episodes)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policies", default="scripted", help="comma-separated policy names or import paths")
    parser.add_argument("--checkpoint", default=None, help="passed to every policy's factory")
    parser.add_argument("--policy-kwargs", type=json.loads, action="append", default=None, metavar="JSON",
                        help='factory keyword arguments, e.g. \'{"backend": "onnx"}\' for PoseDP on ONNX Runtime; '
                             'repeat it to compare variants in one run (default: {})')
    parser.add_argument("--quick-model", choices=("cpu", "paper"), default=None,
                        help="evaluate PoseDP of this size trained briefly (replaces --policies/--checkpoint)")
    parser.add_argument("--tasks", default="all")
    parser.add_argument("--splits", default="id,ood")
    parser.add_argument("--episodes", type=int, default=2, help="per task and split")
    parser.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    parser.add_argument("--batch-sizes", default="1", help="comma-separated batch sizes (B > 1: batched policies)")
    parser.add_argument("--physics-threads", default="auto",
                        help="comma-separated physics threads per worker for B > 1, or auto (the harness's default)")
    parser.add_argument("--max-steps", type=int, default=None, help="cut episodes short (projection by steps)")
    parser.add_argument("--reference", type=Path, default=REFERENCE,
                        help="results file whose mean steps per episode the projection uses with --max-steps")
    args = parser.parse_args()
    tasks, splits = tuple(resolve_tasks(args.tasks)), tuple(args.splits.split(","))
    counts = [int(w) for w in args.workers.split(",")]
    sizes = [int(b) for b in args.batch_sizes.split(",")]
    threads = [None if t == "auto" else int(t) for t in args.physics_threads.split(",")]
    variants = args.policy_kwargs or [{}]
    ref_steps = reference_steps(args.reference) if args.max_steps else None
    with tempfile.TemporaryDirectory() as tmp:
        policies, checkpoint = args.policies.split(","), args.checkpoint
        if args.quick_model:
            policies, checkpoint = ["posedp"], quick_checkpoint(args.quick_model, tasks[0], tmp)
        print(f"{os.cpu_count()} CPUs; {len(tasks)} tasks x {len(splits)} splits x {args.episodes} episodes per run"
              + (f"; max {args.max_steps} steps, projected at {ref_steps:.0f} steps per episode ({args.reference})"
                 if ref_steps else "")
              + (f"; no reference results at {args.reference}: projected by the cut episodes (--reference)"
                 if args.max_steps and not ref_steps else ""))
        print(f"{'policy':24s} {'workers':>7s} {'batch':>5s} {'threads':>7s} {'episodes':>8s} {'wall s':>7s} "
              f"{'ep/min':>7s} "
              f"{'steps/ep':>8s} {'steps/s':>7s} {'speed-up':>8s} {'cpu s/ep':>8s} {'success':>8s} "
              f"{'load before/after':>18s}  "
              f"full protocol (est.)", flush=True)
        for policy in policies:
            rows = []  # (label, config, projected minutes) of each setting
            for kwargs in variants:
                label = policy + (f" {json.dumps(kwargs, separators=(',', ':'))}" if kwargs else "")
                for w in counts:
                    for b in sizes:
                        for t in (threads if b > 1 else [None]):
                            config = EvalConfig(policy=policy, checkpoint=checkpoint, policy_kwargs=kwargs,
                                                tasks=tasks, splits=splits, episodes=args.episodes, workers=w,
                                                batch_size=b, physics_threads=t, max_steps=args.max_steps,
                                                progress=False)
                            rows.append((label, config, _measure(label, config, ref_steps, rows)))
            _print_best(rows)


def _measure(label: str, config: EvalConfig, ref_steps: float | None, earlier: list) -> float:
    """Run ``config`` and print its row (speed-up against the policy's first setting,
    ``earlier[0]``); the full protocol's projected minutes."""
    load0 = os.getloadavg()[0]
    cpu0 = _cpu_s()
    t0 = time.perf_counter()
    doc = evaluate(config)
    wall = time.perf_counter() - t0
    n = len(doc["episodes"])
    steps = sum(e["steps"] for e in doc["episodes"])
    cpu = (_cpu_s() - cpu0) / n
    rate = n / wall * 60
    step_rate = steps / wall
    full_min = (FULL_PROTOCOL_EPISODES * ref_steps / step_rate / 60 if ref_steps
                else FULL_PROTOCOL_EPISODES / rate)
    speed_up = earlier[0][2] / full_min if earlier else 1.0
    succ = sum(e["success"] for e in doc["episodes"])
    fallbacks = sum(e["batch_fallback"] is not None for e in doc["episodes"])
    print(f"{label:24s} {config.workers:7d} {config.batch_size:5d} {doc['settings']['physics_threads']:7d} "
          f"{n:8d} {wall:7.1f} {rate:7.1f} {steps / n:8.0f} {step_rate:7.0f} "
          f"{speed_up:7.2f}x {cpu:8.2f} {succ:>4d}/{n:<3d} "
          f"{load0:8.2f}/{os.getloadavg()[0]:<8.2f}  {full_min:.0f} min"
          + (f" ({fallbacks} episodes rerun unbatched)" if fallbacks else ""), flush=True)
    return full_min


def _print_best(rows: list) -> None:
    """The fastest B = 1 setting of the policy's first variant (its plain run) against the
    fastest batched one of any variant: the batched protocol's target is at most half."""
    plain = [r for r in rows if r[1].batch_size == 1 and r[0] == rows[0][0]]
    batched = [r for r in rows if r[1].batch_size > 1]
    if not (plain and batched):
        return
    (pl, pc, pm), (bl, bc, bm) = min(plain, key=lambda r: r[2]), min(batched, key=lambda r: r[2])
    print(f"full protocol: B = 1 best {pm:.0f} min ({pl}, {pc.workers} workers); batched best {bm:.0f} min "
          f"({bl}, {bc.workers} workers, B = {bc.batch_size}, physics threads {bc.physics_threads or 'auto'}): "
          f"{bm / pm:.2f} of B = 1's (target <= 0.5)", flush=True)


def _cpu_s() -> float:
    """CPU seconds of this process and its finished children (the joined workers)."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


if __name__ == "__main__":
    main()
