"""Cost of the learned policies (prints numbers; no pass/fail): milliseconds per
predicted chunk at batch 1 (10 DDIM steps, normalisation included: what ``act`` pays when
it predicts; for RPDP also turning the crop into the encoder's input), and optionally per
training step, for PoseDP, the SPOT-style baseline, RPDP, RPDP w/ Cat, the RISE-like baseline (``rise``: from a
1024-point cloud) and ACT at both sizes, on 1
and 2 torch threads, and RPDP's ratio to PoseDP measured in the same run (the policies of a row are timed in turn, call by call, so that
all see the same machine). Targets: PoseDP
``cpu`` <= 25 ms per chunk; RPDP ``cpu`` <= 2 x PoseDP ``cpu`` (the paper's 140 / 70 ms).
ACT predicts a chunk every step (temporal ensembling): its row is one ``act`` call on two
128 x 96 frames (the backbone on both cameras, the transformer, the ensemble), and its
training step is at ACT's batch of 8 (``--act-train-batch``).

With ``--onnx``, PoseDP's sampler on torch against ONNX Runtime (CPU execution provider,
policies/posedp/onnx_sampler.py) at batch 1 and 8 (``--batches``), timed alternately call
by call so that both see the same machine, with the largest difference between their
chunks. Targets: ``cpu`` <= 25 ms per chunk at batch 1, or <= 5 ms per episode-chunk at
batch 8.

The weights are freshly initialised: the cost does not depend on their values.

    python benchmarks/bench_policy.py [--repeats 30] [--train-batch 80] [--train-steps 0]
        [--policies posedp,spot,rpdp,rpdp-cat,rise,act] [--sizes cpu,paper]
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
from insertbench.policies.rpdp.config import RPDPConfig
from insertbench.policies.rpdp.model import RPDPModel
from insertbench.policies.rpdp.policy import RPDPPolicy
from insertbench.policies.rpdp.rgbd import Frame, encoder_input, frame_of, stack_frames
from insertbench.policies.rise.config import RiseConfig
from insertbench.policies.rise.model import RiseModel
from insertbench.policies.rise.normalizer import RiseNormalizer
from insertbench.policies.rise.policy import RisePolicy

POLICIES = {"posedp": "disentangled", "spot": "mlp", "rpdp": "prgf", "rpdp-cat": "cat", "rise": None}
# A cloud like the env's: 1024 points on the two parts, some 5 cm across, 0.5 m from the camera.
CLOUD = np.random.default_rng(0).uniform([-0.025, -0.025, 0.48], [0.025, 0.025, 0.53], (1024, 3)).astype(np.float32)
RISE_NORMALIZER = RiseNormalizer((0.0, 0.0, 0.5), 0.025, PoseNormalizer((0.4, -0.05, 0.1), (0.5, 0.05, 0.2)))
K_FULL = np.array([[579.4, 0.0, 320.0], [0.0, 579.4, 240.0], [0.0, 0.0, 1.0]])  # a 640 x 480 pinhole


def synthetic_obs(crop_size: int) -> dict:
    """An observation with a crop of noise at 0.5 m (the cost does not depend on the pixels)."""
    rng = np.random.default_rng(0)
    return {"rel_pose": np.array([0.001, -0.002, 0.01, 1, 0, 0, 0, 1, 0], dtype=float),
            "rgb": rng.integers(0, 256, (crop_size, crop_size, 3), dtype=np.uint8),
            "depth": rng.uniform(0.45, 0.55, (crop_size, crop_size)).astype(np.float32),
            "crop_box": np.array([280.0, 200.0, 360.0, 280.0]),
            "target_pose": np.array([0.5, 0.0, 0.1, 1, 0, 0, 0, 1, 0], dtype=float),
            "T_base_camera": np.eye(4).reshape(16)}


def build(name: str, size: str, normalizer: PoseNormalizer):
    """-> (policy, model, one observation, a training batch's observation builder)."""
    if name in ("rpdp", "rpdp-cat"):
        config = RPDPConfig.for_size(size, fusion=POLICIES[name])
        model = RPDPModel(config).eval()
        obs = synthetic_obs(config.crop_size)
        frame = frame_of(obs, K_FULL)
        policy = RPDPPolicy(model, normalizer, K_FULL, Frame(frame.rgb, frame.depth, frame.K_crop, frame.target_c))

        def train_obs(batch):
            crops = encoder_input(*stack_frames([frame] * batch), config.xyz_scale_m)
            return torch.randn(batch, 9), crops, crops
        return policy, model, obs, train_obs
    if name == "rise":
        model = RiseModel(RiseConfig.for_size(size)).eval()
        return _CloudChunks(RisePolicy(model, RISE_NORMALIZER)), model, CLOUD, lambda batch: torch.randn(batch, 1024, 3)
    model = PoseDiffusionModel(PoseDPConfig.for_size(size, encoder=POLICIES[name])).eval()
    return PoseDiffusionPolicy(model, normalizer), model, synthetic_obs(8), lambda batch: torch.randn(batch, 9)


class _CloudChunks:
    """The RISE-like policy's chunk prediction under PoseDP's name (``predict_chunk(obs)``)."""

    def __init__(self, policy: RisePolicy):
        self.policy = policy

    def predict_chunk(self, cloud: np.ndarray) -> np.ndarray:
        return self.policy.predict_actions(cloud[None])


def ms_per_chunk(built: dict, repeats: int) -> dict:
    """Median ms per chunk of each policy, timed in turn call by call (all see the same machine)."""
    for policy, _, obs, _ in built.values():
        for _ in range(2):
            policy.predict_chunk(obs)
    times = {name: [] for name in built}
    for _ in range(repeats):
        for name, (policy, _, obs, _) in built.items():
            t0 = time.perf_counter()
            policy.predict_chunk(obs)
            times[name].append(time.perf_counter() - t0)
    return {name: statistics.median(t) * 1e3 for name, t in times.items()}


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


def ms_per_train_step(built: dict, batch: int, steps: int) -> dict:
    """Median ms per training step of each policy, timed in turn step by step."""
    runs = {}
    for name, (_, model, _, train_obs) in built.items():
        model.train()
        runs[name] = (model, torch.optim.AdamW(model.parameters(), lr=1e-4), train_obs(batch),
                      torch.randn(batch, model.config.horizon, 9).clamp(-1, 1))
    times = {name: [] for name in built}
    for i in range(steps + 1):
        for name, (model, opt, obs, chunk) in runs.items():
            t0 = time.perf_counter()
            loss = model.loss(obs, chunk)
            opt.zero_grad()
            loss.backward()
            opt.step()
            if i >= 1:
                times[name].append(time.perf_counter() - t0)
    for model, *_ in runs.values():
        model.eval()
    return {name: statistics.median(t) * 1e3 for name, t in times.items()}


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
    parser.add_argument("--act-train-batch", type=int, default=8, help="ACT's training batch (ACT: 8)")
    parser.add_argument("--onnx", action="store_true", help="torch against ONNX Runtime for PoseDP's sampler")
    parser.add_argument("--sizes", default=None, help="comma-separated sizes (default cpu,paper; with --onnx cpu)")
    parser.add_argument("--policies", default=",".join([*POLICIES, "act"]), help="comma-separated policies")
    parser.add_argument("--batches", default="1,8", help="with --onnx: comma-separated batch sizes")
    args = parser.parse_args()
    if args.onnx:
        onnx_against_torch((args.sizes or "cpu").split(","), [int(b) for b in args.batches.split(",")],
                           [int(t) for t in args.threads.split(",")], args.repeats)
        return
    normalizer = PoseNormalizer((-0.01, -0.01, -0.015), (0.01, 0.01, 0.06))
    print(f"{'policy':8s} {'size':6s} {'params M':>8s} {'threads':>7s} {'ms/chunk':>9s}"
          + (f" {'ms/train step (b' + str(args.train_batch) + ')':>22s}" if args.train_steps else ""))
    chosen = args.policies.split(",")
    unknown = set(chosen) - {*POLICIES, "act"}
    if unknown:
        parser.error(f"unknown policies {sorted(unknown)}")
    ms, ms_train = {}, {}
    for size in (args.sizes or "cpu,paper").split(","):
        built = {}
        for name in (n for n in chosen if n != "act"):
            torch.manual_seed(0)
            built[name] = build(name, size, normalizer)
        for threads in (int(t) for t in args.threads.split(",")):
            torch.set_num_threads(threads)
            chunk = ms_per_chunk(built, args.repeats)
            train = ms_per_train_step(built, args.train_batch, args.train_steps) if args.train_steps else {}
            for name, (_, model, _, _) in built.items():
                ms[name, size, threads] = chunk[name]
                n_params = sum(p.numel() for p in model.parameters()) / 1e6
                row = f"{name:8s} {size:6s} {n_params:8.2f} {threads:7d} {chunk[name]:9.1f}"
                if train:
                    ms_train[name, size, threads] = train[name]
                    row += f" {train[name]:22.0f}"
                print(row, flush=True)
    for (name, size, threads), value in ms.items():
        if name.startswith("rpdp") and ("posedp", size, threads) in ms:
            line = f"{name} / posedp, {size}, {threads} thread(s): chunk {value / ms['posedp', size, threads]:.2f}x"
            if (name, size, threads) in ms_train:
                line += f", training step {ms_train[name, size, threads] / ms_train['posedp', size, threads]:.2f}x"
            print(line)
    if "act" in chosen:
        act_rows([int(t) for t in args.threads.split(",")], args.repeats, args.act_train_batch, args.train_steps)


if __name__ == "__main__":
    main()
