"""Cost of the pose diffusion policies (prints numbers; no pass/fail): milliseconds per
predicted chunk at batch 1 (10 DDIM steps, normalisation included: what ``act`` pays when
it predicts), and optionally per training step, for PoseDP, the SPOT-style baseline and the
RISE-like baseline (``rise``: from a 1024-point cloud) at both sizes, on 1 and 2 torch
threads. Target: PoseDP ``cpu`` <= 25 ms per chunk.

With ``--onnx``, PoseDP's sampler on torch against ONNX Runtime (CPU execution provider,
policies/posedp/onnx_sampler.py) at batch 1 and 8 (``--batches``), timed alternately call
by call so that both see the same machine, with the largest difference between their
chunks. Targets: ``cpu`` <= 25 ms per chunk at batch 1, or <= 5 ms per episode-chunk at
batch 8.

The weights are freshly initialised: the cost does not depend on their values.

    python benchmarks/bench_policy.py [--repeats 30] [--train-batch 80] [--train-steps 0] [--policies posedp,spot,rise]
    python benchmarks/bench_policy.py --onnx [--sizes cpu,paper] [--batches 1,8] [--threads 1,2]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import torch

from insertbench.policies.posedp.config import PoseDPConfig
from insertbench.policies.posedp.model import PoseDiffusionModel
from insertbench.policies.posedp.normalizer import PoseNormalizer
from insertbench.policies.posedp.policy import PoseDiffusionPolicy
from insertbench.policies.rise.config import RiseConfig
from insertbench.policies.rise.model import RiseModel
from insertbench.policies.rise.normalizer import RiseNormalizer
from insertbench.policies.rise.policy import RisePolicy

POLICIES = {"posedp": "disentangled", "spot": "mlp"}
# A cloud like the env's: 1024 points on the two parts, some 5 cm across, 0.5 m from the camera.
CLOUD = np.random.default_rng(0).uniform([-0.025, -0.025, 0.48], [0.025, 0.025, 0.53], (1024, 3)).astype(np.float32)
RISE_NORMALIZER = RiseNormalizer((0.0, 0.0, 0.5), 0.025, PoseNormalizer((0.4, -0.05, 0.1), (0.5, 0.05, 0.2)))


def ms_per_chunk(policy: PoseDiffusionPolicy | RisePolicy, repeats: int) -> float:
    if isinstance(policy, RisePolicy):
        predict = lambda: policy.predict_actions(CLOUD[None])  # noqa: E731
    else:
        obs = {"rel_pose": np.array([0.001, -0.002, 0.01, 1, 0, 0, 0, 1, 0], dtype=float)}
        predict = lambda: policy.predict_chunk(obs)  # noqa: E731
    for _ in range(3):
        predict()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        predict()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def onnx_against_torch(sizes: list[str], batches: list[int], threads: list[int], repeats: int) -> None:
    """Rows of ms per call and per episode-chunk, torch and ONNX Runtime, and max |difference| (m / R6D)."""
    normalizer = PoseNormalizer((-0.01, -0.01, -0.015), (0.01, 0.01, 0.06))
    print(f"{'size':6s} {'threads':>7s} {'batch':>5s} {'torch ms':>9s} {'onnx ms':>8s} {'torch ms/ep':>11s} "
          f"{'onnx ms/ep':>10s} {'speed-up':>8s} {'max |diff|':>10s}  (export s)")
    for size in sizes:
        torch.manual_seed(0)
        model = PoseDiffusionModel(PoseDPConfig.for_size(size)).eval()
        policy = PoseDiffusionPolicy(model, normalizer)
        t0 = time.perf_counter()
        onnx_policy = PoseDiffusionPolicy(model, normalizer, backend="onnx")
        export_s = time.perf_counter() - t0
        for n_threads in threads:
            torch.set_num_threads(n_threads)
            for batch in batches:
                rel = np.tile([0.001, -0.002, 0.01, 1, 0, 0, 0, 1, 0], (batch, 1)).astype(float)
                rel[:, :3] += np.random.default_rng(0).normal(0, 0.003, (batch, 3))
                times = {"torch": [], "onnx": []}
                for i in range(repeats + 3):
                    for name, p in (("torch", policy), ("onnx", onnx_policy)):
                        gens = [torch.Generator().manual_seed(s) for s in range(batch)]
                        t = time.perf_counter()
                        chunk = p.predict_rel_poses(rel, gens)
                        if i >= 3:
                            times[name].append(time.perf_counter() - t)
                        if name == "torch":
                            reference = chunk
                diff = np.abs(chunk - reference).max()
                t_ms, o_ms = (statistics.median(times[k]) * 1e3 for k in ("torch", "onnx"))
                print(f"{size:6s} {n_threads:7d} {batch:5d} {t_ms:9.1f} {o_ms:8.1f} {t_ms / batch:11.1f} "
                      f"{o_ms / batch:10.1f} {t_ms / o_ms:7.2f}x {diff:10.1e}  ({export_s:.0f})", flush=True)


def ms_per_train_step(model: PoseDiffusionModel, batch: int, steps: int) -> float:
    model.train()
    opt = torch.optim.AdamW(model.parameters(), lr=1e-4)
    obs = torch.randn(batch, 1024, 3) if isinstance(model, RiseModel) else torch.randn(batch, 9)
    chunk = torch.randn(batch, model.config.horizon, 9).clamp(-1, 1)
    times = []
    for i in range(steps + 2):
        t0 = time.perf_counter()
        loss = model.loss(obs, chunk)
        opt.zero_grad()
        loss.backward()
        opt.step()
        if i >= 2:
            times.append(time.perf_counter() - t0)
    model.eval()
    return statistics.median(times) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=30, help="chunks timed per row (median reported)")
    parser.add_argument("--train-batch", type=int, default=80)
    parser.add_argument("--train-steps", type=int, default=0, help="training steps timed per row (0: skip)")
    parser.add_argument("--threads", default="1,2")
    parser.add_argument("--policies", default="posedp,spot,rise", help="comma-separated, of posedp, spot, rise")
    parser.add_argument("--onnx", action="store_true", help="torch against ONNX Runtime for PoseDP's sampler")
    parser.add_argument("--sizes", default="cpu", help="with --onnx: comma-separated sizes")
    parser.add_argument("--batches", default="1,8", help="with --onnx: comma-separated batch sizes")
    args = parser.parse_args()
    if args.onnx:
        onnx_against_torch(args.sizes.split(","), [int(b) for b in args.batches.split(",")],
                           [int(t) for t in args.threads.split(",")], args.repeats)
        return
    normalizer = PoseNormalizer((-0.01, -0.01, -0.015), (0.01, 0.01, 0.06))
    print(f"{'policy':7s} {'size':6s} {'params M':>8s} {'threads':>7s} {'ms/chunk':>9s}"
          + (f" {'ms/train step (b' + str(args.train_batch) + ')':>22s}" if args.train_steps else ""))
    for name in args.policies.split(","):
        for size in ("cpu", "paper"):
            torch.manual_seed(0)
            if name == "rise":
                model = RiseModel(RiseConfig.for_size(size)).eval()
                policy = RisePolicy(model, RISE_NORMALIZER)
            else:
                model = PoseDiffusionModel(PoseDPConfig.for_size(size, encoder=POLICIES[name])).eval()
                policy = PoseDiffusionPolicy(model, normalizer)
            n_params = sum(p.numel() for p in model.parameters()) / 1e6
            for threads in (int(t) for t in args.threads.split(",")):
                torch.set_num_threads(threads)
                row = f"{name:7s} {size:6s} {n_params:8.2f} {threads:7d} {ms_per_chunk(policy, args.repeats):9.1f}"
                if args.train_steps:
                    row += f" {ms_per_train_step(model, args.train_batch, args.train_steps):22.0f}"
                print(row, flush=True)


if __name__ == "__main__":
    main()
