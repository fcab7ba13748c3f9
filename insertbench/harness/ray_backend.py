"""The Ray backend (``--backend ray [--address ADDR]``): episodes in Ray actors, commands in
Ray tasks, on a Ray cluster (the ``ray`` extra: ``pip install 'insertbench[ray]'``). The
core never imports this module.

Each actor is one worker: it builds the policy once and runs the episodes it is sent with
the local pool's code (insertbench.harness.worker.JobRunner), one job (an episode, or a
batch of one task) at a time. The isolation guarantees are the local pool's:

- every reset()/act() call sets a deadline the actor keeps; the driver asks each busy
  actor for it (a second thread of the actor answers, ``max_concurrency=2``) and kills an
  actor past it with ``ray.kill``: the episode is recorded as ``policy_error`` with its
  progress up to the hang, and a fresh actor takes its place. An actor that cannot answer
  for a whole step timeout (a policy holding the interpreter in native code) counts as hung;
- an actor that dies (a crash in native code, ``os._exit``) costs the episode it was on;
  unlike a local worker's shared memory, its record keeps the progress the actor last
  reported (polled every ``POLL_S``), which may lag the crash by a few steps;
- a failed batch's unended episodes are rerun one by one, unbatched;
- a policy that fails to load, or an error in the environment, stops the run.

On an existing cluster the workers' nodes need insertbench (and the policy's package)
installed, and the checkpoints and datasets at the same paths (a shared file system).
"""

from __future__ import annotations

import dataclasses
import os
import sys
import time
import traceback
from collections import deque
from dataclasses import dataclass, field

import ray

from insertbench.harness.backends import Backend, Command, CommandResult, run_command
from insertbench.harness.episode import EpisodeJob, Progress, Watch, record
from insertbench.harness.pool import HarnessError, batches, rerun_unbatched, take_next
from insertbench.harness.worker import SINGLE_THREAD_ENV, WorkerConfig

POLL_S = 0.2  # how often busy actors are asked for their deadline


class _LocalWatch(Watch):
    """The worker's deadline and progress, kept in the actor for the driver to ask."""

    def __init__(self, config: WorkerConfig):
        self.config = config
        self.deadline, self.phase, self.steps, self.last = 0.0, "idle", 0, Progress()

    def begin(self, phase: str, step: int = 0) -> None:
        limit = self.config.load_timeout_s if phase == "load" else self.config.step_timeout_s
        self.phase, self.steps, self.deadline = phase, step, time.monotonic() + limit

    def end(self) -> None:
        self.deadline, self.phase = 0.0, "idle"

    def progress(self, p: Progress) -> None:
        self.last = dataclasses.replace(p)

    def status(self) -> dict:
        overdue = time.monotonic() - self.deadline if self.deadline else None
        return {"overdue_s": overdue, "phase": self.phase, "progress": dataclasses.asdict(self.last)}


@ray.remote(max_concurrency=2)  # run() on one thread, status() answered on the other
class EpisodeActor:
    def __init__(self, config: WorkerConfig, sys_path: list[str]):
        # The driver's import path, as spawned local workers inherit it (policies beside the user).
        sys.path[:0] = [p for p in sys_path if p not in sys.path]
        self.config, self.watch, self.runner = config, _LocalWatch(config), None

    def load(self) -> tuple:
        from insertbench.harness.worker import JobRunner, build_policy, torch_single_thread

        try:
            self.watch.begin("load")
            policy, observations, meta = build_policy(self.config)
            self.watch.end()
        except Exception:
            return ("load_error", traceback.format_exc())
        torch_single_thread()
        self.runner = JobRunner(policy, observations, meta, self.config)
        return ("ready", meta)

    def run(self, jobs: list[EpisodeJob]) -> tuple:
        from insertbench.gl import RenderingUnavailable
        from insertbench.harness.episode import BatchError

        done: list[dict] = []
        try:
            self.runner.run(jobs, self.watch, done.append)
        except BatchError as exc:
            return ("batch_failed", done, [job.key for job in exc.jobs], str(exc)[:2000])
        except RenderingUnavailable as exc:
            return ("error", done, str(exc))
        except Exception:  # the env or the harness failed, not the policy: stop the run
            return ("error", done, traceback.format_exc())
        return ("done", done)

    def status(self) -> dict:
        return self.watch.status()


@ray.remote(num_cpus=1)
def _command_task(argv: tuple[str, ...], env: dict) -> CommandResult:
    return run_command(argv, env)


@dataclass
class _Actor:
    handle: object
    pending: object  # the ObjectRef of load() or run()
    ready: bool = False
    jobs: list[EpisodeJob] = field(default_factory=list)
    batched: bool = False
    job_started: float = 0.0
    status_ref: object = None
    status_asked: float = 0.0
    last_answer: float = field(default_factory=time.monotonic)
    last_status: dict = field(default_factory=lambda: {"phase": "load", "progress": dataclasses.asdict(Progress())})


class RayBackend(Backend):
    name = "ray"

    def __init__(self, workers: int, address: str | None = None):
        if workers < 1:
            raise ValueError(f"need at least one worker, got {workers}")
        self.workers, self.address = workers, address
        if not ray.is_initialized():
            kwargs = {"address": address} if address else {"num_cpus": workers}
            ray.init(include_dashboard=False, log_to_driver=False, **kwargs)
            self._started = True
        else:
            self._started = False

    def close(self) -> None:
        if self._started and ray.is_initialized():
            ray.shutdown()

    # -------------------------------------------------------------------- episodes
    def _start(self, config: WorkerConfig) -> _Actor:
        env = {**SINGLE_THREAD_ENV, **{k: os.environ[k] for k in SINGLE_THREAD_ENV if k in os.environ}}
        if "MUJOCO_GL" in os.environ:
            env["MUJOCO_GL"] = os.environ["MUJOCO_GL"]
        handle = EpisodeActor.options(num_cpus=1, runtime_env={"env_vars": env}).remote(config, list(sys.path))
        return _Actor(handle, handle.load.remote())

    def run_episodes(self, config, jobs, batch_size, on_ready, on_result) -> None:
        self.config, self.batch_size = config, batch_size
        pending = deque(batches(jobs, batch_size))
        actors = [self._start(config) for _ in range(min(self.workers, len(pending)))]
        try:
            while pending or any(a.jobs for a in actors):
                for a in actors:
                    if take_next(a, pending):
                        a.pending, a.last_answer = a.handle.run.remote(a.jobs), time.monotonic()
                refs = [a.pending for a in actors if a.pending is not None]
                finished = set(ray.wait(refs, num_returns=len(refs), timeout=POLL_S)[0]) if refs else set()
                actors = [self._check(a, a.pending in finished, pending, on_ready, on_result) for a in actors]
                actors = [a for a in actors if a is not None]
        except BaseException:
            for a in actors:
                ray.kill(a.handle, no_restart=True)
            raise
        for a in actors:
            ray.kill(a.handle, no_restart=True)

    def _check(self, a: _Actor, finished: bool, pending: deque, on_ready, on_result) -> _Actor | None:
        if finished:
            ref, a.pending = a.pending, None
            try:
                reply = ray.get(ref)
            except ray.exceptions.RayActorError as exc:
                return self._lost(a, pending, on_result, f"the Ray actor died ({type(exc).__name__}) during the "
                                  f"episode; its progress is the last it reported (step "
                                  f"{a.last_status['progress']['steps']}, polled every {POLL_S:g} s)")
            return self._handle(a, reply, pending, on_ready, on_result)
        if a.ready and not a.jobs:
            return a
        self._poll_status(a)
        overdue = a.last_status.get("overdue_s")
        silent = time.monotonic() - a.last_answer
        limit = self.config.step_timeout_s if a.ready else self.config.load_timeout_s
        if (overdue is not None and overdue > 0) or silent > limit + 5.0:
            ray.kill(a.handle, no_restart=True)
            phase = a.last_status["phase"]
            if not a.ready:
                raise HarnessError(f"loading the policy {self.config.policy_target} took longer than "
                                   f"{self.config.load_timeout_s:g} s")
            if not a.jobs:
                return self._start(self.config)
            return self._lost(a, pending, on_result,
                              f"{phase}() exceeded the step timeout of {self.config.step_timeout_s:g} s at step "
                              f"{a.last_status['progress']['steps']}; the actor was killed and replaced")
        return a

    def _poll_status(self, a: _Actor) -> None:
        """Ask a busy actor for its deadline and progress, one question at a time."""
        if a.status_ref is not None:
            ready, _ = ray.wait([a.status_ref], timeout=0)
            if not ready:
                return
            try:
                a.last_status = ray.get(a.status_ref)
                a.last_answer = time.monotonic()
            except ray.exceptions.RayActorError:
                pass  # the actor died: its run() reference says so
            a.status_ref = None
        if time.monotonic() - a.status_asked >= POLL_S:
            a.status_ref, a.status_asked = a.handle.status.remote(), time.monotonic()

    def _handle(self, a: _Actor, reply: tuple, pending, on_ready, on_result) -> _Actor | None:
        kind = reply[0]
        if kind == "load_error":
            raise HarnessError(f"the policy failed to load ({self.config.policy_target}):\n{reply[1]}")
        if kind == "ready":
            a.ready, meta = True, reply[1]
            if self.batch_size > 1 and not meta["batched"]:
                raise HarnessError(f"the policy {self.config.policy_target} does not implement the batched "
                                   f"protocol (reset_batch, act_batch): run it with batch size 1")
            on_ready({k: v for k, v in meta.items() if k != "batched"})
            return a
        for rec in reply[1]:
            key = (rec["env_id"], rec["split"], rec["index"])
            if key not in [job.key for job in a.jobs]:
                raise HarnessError(f"an actor reported an episode it was not running: {rec}")
            a.jobs = [job for job in a.jobs if job.key != key]
            on_result(rec)
        if kind == "batch_failed":
            rerun_unbatched(a, pending, reply[3])
        elif kind == "error":
            where = f"episodes {[job.key for job in a.jobs]}" if a.jobs else "an actor"
            raise HarnessError(f"{where} failed in the environment, not in the policy:\n{reply[2]}")
        elif a.jobs:
            raise HarnessError(f"an actor ended its job without reporting {[job.key for job in a.jobs]}")
        return a

    def _lost(self, a: _Actor, pending: deque, on_result, message: str) -> _Actor | None:
        """The actor is gone: a single episode is recorded as ``policy_error`` (with its
        progress), a batch's unended episodes are rerun unbatched; a fresh actor if needed."""
        if not a.ready:
            raise HarnessError(f"a Ray actor died while loading the policy {self.config.policy_target}")
        if a.batched:
            rerun_unbatched(a, pending, message)
        elif a.jobs:
            elapsed = time.monotonic() - a.job_started
            progress = Progress.from_dict(a.last_status["progress"])
            on_result(record(a.jobs[0], progress, success=False, failure_class="policy_error",
                             failure_message=message, success_time_s=None, wall_s=elapsed,
                             policy_s=min(elapsed, self.config.step_timeout_s)))
            a.jobs = []
        return self._start(self.config) if pending else None

    # -------------------------------------------------------------------- commands
    def run_commands(self, commands: list[Command], on_done) -> None:
        refs = {_command_task.remote(cmd.argv, cmd.env): cmd for cmd in commands}
        try:
            while refs:
                ready, _ = ray.wait(list(refs), num_returns=1)
                for ref in ready:
                    on_done(refs.pop(ref), ray.get(ref))
        except BaseException:
            for ref in refs:
                ray.cancel(ref, force=True)
            raise
