"""``evaluate(EvalConfig)``: a policy on tasks x splits x episodes, in worker processes,
into a results document (and file), resumable after a kill.

    doc = evaluate(EvalConfig(policy="scripted", tasks=("InsertBench/Plug-v1",), episodes=3))
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

import insertbench
from insertbench.harness import loading, results
from insertbench.harness.episode import EpisodeJob
from insertbench.harness.backends import BACKENDS, Backend, LocalBackend
from insertbench.harness.pool import HarnessError
from insertbench.harness.seeds import SEED_MODES, salt_digest, salt_from_environment
from insertbench.harness.worker import WorkerConfig
from insertbench.physics_threads import available_cpus
from insertbench.tasks import SPLITS, registered_ids

DEFAULT_STEP_TIMEOUT_S = 30.0


def default_workers() -> int:
    """One worker per core this process may use (episodes are single-threaded)."""
    return max(1, available_cpus())


def default_physics_threads(workers: int, batch_size: int) -> int:
    """Threads per worker for its batch's physics: one per episode of the batch, at most
    the worker's share of the CPUs (with as many workers as cores, 1: a second thread per
    worker has no core to run on)."""
    return max(1, min(batch_size, available_cpus() // workers))


@dataclass(frozen=True)
class EvalConfig:
    policy: str = "scripted"  # entry-point name or package.module:factory
    checkpoint: str | None = None
    policy_kwargs: dict = field(default_factory=dict)
    tasks: tuple[str, ...] = tuple(registered_ids())
    splits: tuple[str, ...] = ("id", "ood")
    episodes: int = 100  # per task and split
    workers: int = field(default_factory=default_workers)
    batch_size: int = 1  # episodes per worker in lock-step (the policy's batched protocol when > 1)
    physics_threads: int | None = None  # per worker, for a batch's physics; None: default_physics_threads
    step_timeout_s: float = DEFAULT_STEP_TIMEOUT_S  # per reset()/act() call
    load_timeout_s: float = 600.0  # for building the policy (checkpoint loading)
    seeds: str = "public"  # or "salted" (salt from INSERTBENCH_SEED_SALT)
    max_steps: int | None = None  # stop episodes early: smoke tests only, not the benchmark protocol
    out: str | None = None  # results file; None keeps the results in memory only
    resume: bool = False
    progress: bool = True
    backend: str = "local"  # where the episodes run (insertbench.harness.backends): local | ray
    address: str | None = None  # the Ray cluster's address (backend "ray"; None: a local Ray instance)

    def validate(self) -> None:
        known = registered_ids()
        bad = [t for t in self.tasks if t not in known]
        if bad or not self.tasks:
            raise ValueError(f"unknown tasks {bad}; known: {', '.join(known)}")
        if not self.splits or any(s not in SPLITS for s in self.splits):
            raise ValueError(f"splits must be a non-empty subset of {SPLITS}, got {self.splits}")
        if len(set(self.tasks)) != len(self.tasks) or len(set(self.splits)) != len(self.splits):
            raise ValueError("tasks and splits must not repeat")
        if self.episodes < 1:
            raise ValueError(f"episodes must be >= 1, got {self.episodes}")
        if self.workers < 1:
            raise ValueError(f"workers must be >= 1, got {self.workers}")
        if self.batch_size < 1:
            raise ValueError(f"batch_size must be >= 1, got {self.batch_size}")
        if self.physics_threads is not None and self.physics_threads < 1:
            raise ValueError(f"physics_threads must be >= 1 or None, got {self.physics_threads}")
        if not self.step_timeout_s > 0 or not self.load_timeout_s > 0:
            raise ValueError("timeouts must be > 0 s")
        if self.seeds not in SEED_MODES:
            raise ValueError(f"seeds must be one of {SEED_MODES}, got {self.seeds!r}")
        if self.max_steps is not None and self.max_steps < 1:
            raise ValueError(f"max_steps must be >= 1 or None, got {self.max_steps}")
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")
        if self.address is not None and self.backend != "ray":
            raise ValueError("address is the Ray cluster's: it needs backend 'ray'")
        if self.resume and self.out is None:
            raise ValueError("resume needs the results file (out) of the run to resume")
        try:
            json.dumps(self.policy_kwargs, allow_nan=False)
        except (TypeError, ValueError):
            raise ValueError(f"policy_kwargs must be JSON data (they are recorded), "
                             f"got {self.policy_kwargs!r}") from None


def evaluate(config: EvalConfig, backend: Backend | None = None) -> dict:
    """Run the evaluation and return the results document (also written to ``config.out``).
    The episodes run on ``backend`` (default: the one ``config`` names, made and closed here)."""
    config.validate()
    ref = loading.resolve(config.policy)
    physics_threads = min(config.batch_size, config.physics_threads or
                          default_physics_threads(config.workers, config.batch_size))
    salt = salt_from_environment() if config.seeds == "salted" else None
    expected = {
        "policy": {"id": ref.policy_id, "target": ref.target, "source": ref.source, "checkpoint": config.checkpoint,
                   "checkpoint_sha256": loading.checkpoint_hash(config.checkpoint),
                   "kwargs": dict(config.policy_kwargs)},
        "seeds": {"mode": config.seeds, "salt_sha256": salt_digest(salt) if salt else None},
        "settings": {"tasks": list(config.tasks), "splits": list(config.splits), "episodes": config.episodes,
                     "workers": config.workers, "batch_size": config.batch_size,
                     "physics_threads": physics_threads,
                     "step_timeout_s": float(config.step_timeout_s),
                     "max_steps": config.max_steps},
        "tasks": results.task_fingerprints(config.tasks),
    }
    out = Path(config.out) if config.out else None
    header, done, complete = _previous_run(out, config, expected)
    if complete is not None:  # resuming a run that had finished: nothing left to do
        return complete
    finished = {(e["env_id"], e["split"], e["index"]): e for e in done}
    jobs = [EpisodeJob.of(t, s, i, salt) for t in config.tasks for s in config.splits
            for i in range(config.episodes) if (t, s, i) not in finished]
    episodes = list(finished.values())
    log = results.EpisodeLog(results.log_path(out), None) if out and header is not None else None

    def on_ready(meta: dict) -> None:
        nonlocal header, log
        if header is None:
            policy = dict(expected["policy"], **meta)
            header = results.build_header(policy=policy, seeds=expected["seeds"], settings=expected["settings"],
                                          tasks=expected["tasks"])
            if out is not None:
                log = results.EpisodeLog(results.log_path(out), header)
        elif any(header["policy"].get(k) != v for k, v in meta.items()):  # .get: training, crop_size absent in older logs
            raise HarnessError(f"the policy declares {meta}, but the run was started with "
                               f"{ {k: header['policy'].get(k) for k in meta} }")

    bar = tqdm(total=len(jobs) + len(done), initial=len(done), desc=f"eval {ref.policy_id}", unit="ep",
               disable=not config.progress)
    n_success = sum(e["success"] for e in done)

    def on_result(rec: dict) -> None:
        nonlocal n_success
        if log is not None:
            log.append(rec)
        episodes.append(rec)
        n_success += rec["success"]
        bar.update(1)
        bar.set_postfix(success=f"{n_success}/{len(episodes)}")

    worker_config = WorkerConfig(policy_target=ref.target, checkpoint=config.checkpoint,
                                 policy_kwargs=dict(config.policy_kwargs), step_timeout_s=config.step_timeout_s,
                                 load_timeout_s=config.load_timeout_s, max_steps=config.max_steps,
                                 physics_threads=physics_threads, import_dir=os.getcwd())
    own = backend is None and bool(jobs)
    try:
        if jobs:
            backend = backend or make_backend(config.backend, config.workers, config.address)
            backend.run_episodes(worker_config, jobs, config.batch_size, on_ready, on_result)
    finally:
        if own and backend is not None:
            backend.close()
        bar.close()
        if log is not None:
            log.close()
    doc = results.finalise(header, episodes)
    if out is not None:
        results.write_json_atomic(out, doc)
        results.log_path(out).unlink(missing_ok=True)
    return doc


def make_backend(name: str, workers: int, address: str | None = None) -> Backend:
    """The backend ``name`` (``BACKENDS``); ``address`` is the Ray cluster's (None: a local
    Ray instance with ``workers`` CPUs)."""
    if name == "local":
        if address is not None:
            raise ValueError("--address is the Ray cluster's: it needs --backend ray")
        return LocalBackend(workers)
    if name == "ray":
        try:
            from insertbench.harness.ray_backend import RayBackend
        except ImportError as exc:
            raise ImportError(f"the ray backend needs Ray ({exc}): pip install 'insertbench[ray]'") from None
        return RayBackend(workers, address)
    raise ValueError(f"unknown backend {name!r}; known: {', '.join(BACKENDS)}")


# Header fields a resumed run must share with the run it continues (workers and physics
# threads may differ: they change the speed, not the results).
def _run_identity(header: dict) -> dict:
    policy = {k: header["policy"][k] for k in ("id", "target", "checkpoint_sha256", "kwargs")}
    settings = {k: v for k, v in header["settings"].items() if k not in ("workers", "physics_threads")}
    return {"policy": policy, "seeds": header["seeds"], "settings": settings, "tasks": header["tasks"]}


def _previous_run(out: Path | None, config: EvalConfig, expected: dict):
    """(header, finished episodes, None) to continue from the log: (None, [], None) for a
    fresh run; (None, [], document) when ``out`` is already complete."""
    if out is None:
        return None, [], None
    log = results.log_path(out)
    if not config.resume:
        if log.exists():
            raise HarnessError(f"{log} holds a partial run: continue it with --resume, or delete it")
        if out.exists():
            raise HarnessError(f"{out} exists: choose another --out, or delete it")
        return None, [], None
    now = _run_identity(expected)
    if log.exists():
        header, done = results.read_log(log)
    elif out.exists():
        header, done = results.load(out), []
        results.validate(header)
    else:  # nothing written yet: --resume starts the run, so one command line does both
        print(f"nothing to resume at {out}: starting the run", file=sys.stderr)
        return None, [], None
    then = _run_identity(header)
    if then != now:
        diff = [k for k in now if then[k] != now[k]]
        raise HarnessError(f"cannot resume {out}: its {', '.join(diff)} differ from this run's "
                           f"(was {[then[k] for k in diff]}, now {[now[k] for k in diff]})")
    if header.get("insertbench_version") != insertbench.__version__ or \
            header["git"]["commit"] != results.git_state()["commit"]:
        raise HarnessError(f"cannot resume {out}: it was started with insertbench {header['insertbench_version']} "
                           f"at commit {header['git']['commit']}; the code has changed since")
    if not log.exists():
        return None, [], header
    return header, results.first_records(done), None
