"""Run episodes on worker processes and survive the policy.

One job at a time per worker, sent over its own pipe, so the pool always knows which
episodes a worker is on: one episode, or with ``batch_size`` B > 1 a batch of up to B
consecutive episodes of one task, run in lock-step with the policy's batched protocol. The
pool watches each worker's shared deadline
(insertbench.harness.worker): past it, the worker is killed, the episode is recorded as
``policy_error`` ("exceeded the step timeout"), and a fresh worker takes its place. A
worker that dies mid-episode (a crash in the policy's native code, say) costs that episode
the same way. What stops the run instead: the policy failing to load (every episode would
fail the same way), the environment raising (a benchmark bug, not the policy's), and a
worker stopped from outside (SIGTERM, SIGINT or SIGHUP from a user or a session's end: the
episode's outcome is unknown, so it is not recorded, and ``--resume`` runs it again).

A batch's failure costs none of its episodes: when a batched call raises, hangs or kills
the worker, the batch's episodes that had not ended are rerun one by one, unbatched, from
their start (their seeds make the rerun exact), each recording why in ``batch_fallback``.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from multiprocessing.connection import wait

from insertbench.harness.episode import EpisodeJob, record
from insertbench.harness.worker import (DEADLINE, N_SHARED, SINGLE_THREAD_ENV, WorkerConfig, phase_of,
                                        progress_of, worker_main)

POLL_S = 0.1  # how often deadlines are checked while no worker reports
# Exit codes of a worker stopped by a signal someone sent it (the pool itself only sends
# SIGKILL): not the policy's doing, so not the policy's failure.
STOPPED_FROM_OUTSIDE = {-signal.SIGTERM: "SIGTERM", -signal.SIGINT: "SIGINT", -signal.SIGHUP: "SIGHUP"}
START_METHOD = "spawn"  # never fork: a parent holding a GL context hangs fork-started workers


class HarnessError(RuntimeError):
    pass


@dataclass
class _Worker:
    proc: mp.Process
    conn: object
    shared: object
    jobs: list[EpisodeJob] = field(default_factory=list)  # the episodes it runs, not yet reported
    batched: bool = False  # they were sent as a batch
    job_started: float = 0.0
    ready: bool = False


@contextlib.contextmanager
def _single_thread_env():
    """Spawned workers inherit the environment: one BLAS/OpenMP thread each, unless the
    user chose otherwise."""
    added = {k: v for k, v in SINGLE_THREAD_ENV.items() if k not in os.environ}
    os.environ.update(added)
    try:
        yield
    finally:
        for k in added:
            os.environ.pop(k, None)


def batches(jobs: list[EpisodeJob], batch_size: int) -> list[list[EpisodeJob]]:
    """``jobs`` in order, cut into runs of at most ``batch_size`` consecutive jobs of one task."""
    out: list[list[EpisodeJob]] = []
    for job in jobs:
        if out and len(out[-1]) < batch_size and out[-1][0].env_id == job.env_id:
            out[-1].append(job)
        else:
            out.append([job])
    return out


class WorkerPool:
    def __init__(self, config: WorkerConfig, n_workers: int, batch_size: int = 1):
        if n_workers < 1 or batch_size < 1:
            raise ValueError(f"need at least one worker and a batch size >= 1, got {n_workers}, {batch_size}")
        self.config, self.n_workers, self.batch_size = config, n_workers, batch_size
        self._ctx = mp.get_context(START_METHOD)

    def _start(self) -> _Worker:
        parent_conn, child_conn = self._ctx.Pipe()
        shared = self._ctx.RawArray("d", N_SHARED)
        proc = self._ctx.Process(target=worker_main, args=(child_conn, shared, self.config), daemon=True,
                                 name="insertbench-worker")
        with _single_thread_env():
            proc.start()
        child_conn.close()
        return _Worker(proc, parent_conn, shared)

    def run(self, jobs: list[EpisodeJob], on_ready: Callable[[dict], None], on_result: Callable[[dict], None]) -> None:
        """Run every job; ``on_ready(meta)`` once per started worker (the policy's declared
        observations, privilege and obs_mode), ``on_result(record)`` once per job."""
        pending = deque(batches(jobs, self.batch_size))
        workers = [self._start() for _ in range(min(self.n_workers, len(pending)))]
        try:
            while pending or any(w.jobs for w in workers):
                for w in workers:
                    if take_next(w, pending):
                        w.conn.send(w.jobs)
                wait([w.conn for w in workers] + [w.proc.sentinel for w in workers], timeout=POLL_S)
                workers = [self._check(w, pending, on_ready, on_result) for w in workers]
                workers = [w for w in workers if w is not None]
        except BaseException:  # stopped (Ctrl-C, a HarnessError): a worker mid-episode hears no stop message
            for w in workers:
                _kill(w)
            raise
        for w in workers:
            _stop(w)

    def _check(self, w: _Worker, pending, on_ready, on_result) -> _Worker | None:
        """Handle ``w``'s messages, death or overrun deadline; returns the worker to keep
        (``w`` or its replacement, None if there is no more work for one)."""
        while w.conn.poll():
            try:
                kind, payload = w.conn.recv()
            except (EOFError, OSError):
                break
            if kind == "ready":
                w.ready = True
                if self.batch_size > 1 and not payload["batched"]:
                    raise HarnessError(f"the policy {self.config.policy_target} does not implement the batched "
                                       f"protocol (reset_batch, act_batch): run it with batch size 1")
                on_ready({k: v for k, v in payload.items() if k != "batched"})
            elif kind == "done":
                key = tuple(payload[k] for k in ("env_id", "split", "index"))
                if key not in [job.key for job in w.jobs]:
                    raise HarnessError(f"a worker reported an episode it was not running: {payload}")
                w.jobs = [job for job in w.jobs if job.key != key]
                on_result(payload)
            elif kind == "batch_failed":
                keys, message = payload
                if sorted(map(tuple, keys)) != sorted(job.key for job in w.jobs):
                    raise HarnessError(f"a worker's batch failed on episodes it was not running: {keys}")
                rerun_unbatched(w, pending, message)
            elif kind == "load_error":
                raise HarnessError(f"the policy failed to load ({self.config.policy_target}):\n{payload}")
            else:
                where = f"episodes {[job.key for job in w.jobs]}" if w.jobs else "a worker"
                raise HarnessError(f"{where} failed in the environment, not in the policy:\n{payload}")
        if not w.proc.is_alive():
            w.proc.join()
            if not w.ready:
                raise HarnessError(f"a worker died while loading the policy {self.config.policy_target} "
                                   f"(exit code {w.proc.exitcode})")
            if w.jobs and w.proc.exitcode in STOPPED_FROM_OUTSIDE:
                raise HarnessError(f"a worker running {[job.key for job in w.jobs]} was stopped from outside "
                                   f"({STOPPED_FROM_OUTSIDE[w.proc.exitcode]}); its episode is not recorded")
            if w.jobs:
                self._fail(w, pending, on_result, f"the worker process died (exit code {w.proc.exitcode}) during "
                                                  f"{phase_of(w.shared)}() at step {progress_of(w.shared).steps}")
            return self._start() if pending else None
        deadline = w.shared[DEADLINE]
        if deadline and time.monotonic() > deadline:
            phase = phase_of(w.shared)
            _kill(w)
            if phase == "load" or not w.jobs:
                raise HarnessError(f"loading the policy {self.config.policy_target} took longer than "
                                   f"{self.config.load_timeout_s:g} s")
            steps = progress_of(w.shared).steps
            self._fail(w, pending, on_result, f"{phase}() exceeded the step timeout of {self.config.step_timeout_s:g} s "
                                              f"at step {steps}; the worker was killed and replaced")
            return self._start() if pending else None
        return w

    def _fail(self, w: _Worker, pending, on_result, message: str) -> None:
        """The worker was lost: a single episode is recorded as ``policy_error``, a batch's
        unended episodes are rerun unbatched."""
        if w.batched:
            rerun_unbatched(w, pending, message)
            return
        elapsed = time.monotonic() - w.job_started
        rec = record(w.jobs[0], progress_of(w.shared), success=False, failure_class="policy_error",
                     failure_message=message, success_time_s=None, wall_s=elapsed,
                     policy_s=min(elapsed, self.config.step_timeout_s))
        w.jobs = []
        on_result(rec)


def take_next(w, pending: deque) -> bool:
    """Give a ready, idle worker (a local one, or a Ray actor) the next job of ``pending``:
    True if it took one (then ``w.jobs`` is what to send it)."""
    if not (w.ready and not w.jobs and pending):
        return False
    w.jobs, w.job_started = list(pending.popleft()), time.monotonic()
    w.batched = len(w.jobs) > 1
    return True


def rerun_unbatched(w, pending: deque, message: str) -> None:
    """Queue ``w``'s unended episodes first, one by one, marked with why."""
    for job in reversed(w.jobs):
        pending.appendleft([replace(job, batch_fallback=f"its batch failed ({message}); rerun unbatched")])
    w.jobs = []


def _kill(w: _Worker) -> None:
    w.proc.kill()  # SIGKILL: a hung policy may ignore anything gentler
    w.proc.join()
    w.conn.close()


def _stop(w: _Worker) -> None:
    if w.proc.is_alive():
        with contextlib.suppress(OSError, ValueError):
            w.conn.send(None)
        w.proc.join(timeout=5)
    if w.proc.is_alive():
        _kill(w)
    else:
        w.proc.join()
