"""Cost of the learned policies (prints numbers; no pass/fail): milliseconds per
predicted chunk at batch 1 (10 DDIM steps, normalisation included: what ``act`` pays when
it predicts), and optionally per training step, for PoseDP, the SPOT-style baseline and
ACT at both sizes, on 1 and 2 torch threads. Target: PoseDP ``cpu`` <= 25 ms per chunk.
ACT predicts a chunk every step (temporal ensembling): its row is one ``act`` call on two
128 x 96 frames (the backbone on both cameras, the transformer, the ensemble), and its
training step is at ACT's batch of 8 (``--act-train-batch``).

With ``--onnx``, PoseDP's sampler on torch against ONNX Runtime (CPU execution provider,
policies/posedp/onnx_sampler.py) at batch 1 and 8 (``--batches``), timed alternately call
by call so that both see the same machine, with the largest difference between their
chunks. Targets: ``cpu`` <= 25 ms per chunk at batch 1, or <= 5 ms per episode-chunk at
batch 8.

The weights are freshly initialised: the cost does not depend on their values.

    python benchmarks/bench_policy.py [--repeats 30] [--train-batch 80] [--train-steps 0] [--policies posedp,spot,act]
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

POLICIES = {"posedp": "disentangled", "spot": "mlp"}


def median_ms(call, repeats: int, warmup: int = 3) -> float:
    """Median wall-clock milliseconds of ``call()`` over ``repeats`` calls after ``warmup``."""
    for _ in range(warmup):
        call()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def ms_per_chunk(policy: PoseDiffusionPolicy, repeats: int) -> float:
    obs = {"rel_pose": np.array([0.001, -0.002, 0.01, 1, 0, 0, 0, 1, 0], dtype=float)}
    return median_ms(lambda: policy.predict_chunk(obs), repeats)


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
    obs, chunk = torch.randn(batch, 9), torch.randn(batch, model.config.horizon, 9).clamp(-1, 1)
    return train_step_ms(model, lambda: model.loss(obs, chunk), steps, lr=1e-4)


def train_step_ms(model: torch.nn.Module, loss_fn, steps: int, lr: float) -> float:
    """Median ms of an AdamW step on ``loss_fn()`` (the model in training mode, 2 warm-up steps)."""
    model.train()
    opt = torch.optim.AdamW(model.parameters(), lr=lr)

    def step():
        loss = loss_fn()
        opt.zero_grad()
        loss.backward()
        opt.step()

    ms = median_ms(step, steps, warmup=2)
    model.eval()
    return ms


def act_rows(threads: list[int], repeats: int, train_batch: int, train_steps: int) -> None:
    """ACT at both sizes: ms per ``act`` call (a chunk predicted and ensembled), and per training step."""
    from insertbench.harness.protocol import TaskInfo
    from insertbench.policies.act.config import ACTConfig, ACTTrainConfig
    from insertbench.policies.act.data import MeanStd
    from insertbench.policies.act.model import ACTModel
    from insertbench.policies.act.policy import ACTPolicy
    from insertbench.policies.act.train import ACTNormalizers

    rng = np.random.default_rng(0)
    pose = np.array([0.3, 0.0, 0.1, 1, 0, 0, 0, -1, 0], dtype=float)
    norm = MeanStd(pose, np.full(9, 0.01))
    for size in ("cpu", "paper"):
        torch.manual_seed(0)
        model = ACTModel(ACTConfig.for_size(size)).eval()
        n_params = sum(p.numel() for p in model.parameters()) / 1e6
        policy = ACTPolicy(model, ACTNormalizers(norm, norm))
        H, W = model.config.image_hw
        obs = {"front_rgb": rng.integers(0, 256, (H, W, 3), dtype=np.uint8),
               "wrist_rgb": rng.integers(0, 256, (H, W, 3), dtype=np.uint8), "ee_pose": pose}
        for n_threads in threads:
            torch.set_num_threads(n_threads)
            policy.reset(TaskInfo("InsertBench/USBC-v1", "id", 30.0, "images", None, 0))
            ms = median_ms(lambda: policy.act(obs), repeats)
            row = f"{'act':7s} {size:6s} {n_params:8.2f} {n_threads:7d} {ms:9.1f}"
            if train_steps:
                row += f" {act_ms_per_train_step(model, ACTTrainConfig(batch_size=train_batch), train_steps):22.0f}"
            print(row, flush=True)


def act_ms_per_train_step(model, train_config, steps: int) -> float:
    b, k = train_config.batch_size, model.config.chunk_size
    frames = torch.randint(0, 256, (b, len(model.config.cameras), *model.config.image_hw, 3), dtype=torch.uint8)
    proprio, actions, is_pad = torch.randn(b, 9), torch.randn(b, k, 9), torch.zeros(b, k, dtype=torch.bool)
    return train_step_ms(model, lambda: model.loss(model.image_tensor(frames), proprio, actions, is_pad,
                                                   train_config.kl_weight)[0], steps, lr=train_config.lr)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=30, help="chunks timed per row (median reported)")
    parser.add_argument("--train-batch", type=int, default=80)
    parser.add_argument("--train-steps", type=int, default=0, help="training steps timed per row (0: skip)")
    parser.add_argument("--threads", default="1,2")
    parser.add_argument("--policies", default="posedp,spot,act", help="comma-separated: posedp, spot, act")
    parser.add_argument("--act-train-batch", type=int, default=8, help="ACT's training batch (ACT: 8)")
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
          + (f" {'ms/train step':>22s}" if args.train_steps else ""))  # batch --train-batch, ACT's --act-train-batch
    chosen = args.policies.split(",")
    unknown = set(chosen) - {*POLICIES, "act"}
    if unknown:
        parser.error(f"unknown policies {sorted(unknown)}")
    threads = [int(t) for t in args.threads.split(",")]
    for name, encoder in POLICIES.items():
        if name not in chosen:
            continue
        for size in ("cpu", "paper"):
            torch.manual_seed(0)
            model = PoseDiffusionModel(PoseDPConfig.for_size(size, encoder=encoder)).eval()
            n_params = sum(p.numel() for p in model.parameters()) / 1e6
            policy = PoseDiffusionPolicy(model, normalizer)
            for n_threads in threads:
                torch.set_num_threads(n_threads)
                row = f"{name:7s} {size:6s} {n_params:8.2f} {n_threads:7d} {ms_per_chunk(policy, args.repeats):9.1f}"
                if args.train_steps:
                    row += f" {ms_per_train_step(model, args.train_batch, args.train_steps):22.0f}"
                print(row, flush=True)
    if "act" in chosen:
        act_rows(threads, args.repeats, args.act_train_batch, args.train_steps)


if __name__ == "__main__":
    main()
