"""The worker process: builds the policy once, then runs the episodes it is sent: one
episode at a time, or a batch of episodes of one task in lock-step with the batched
protocol (insertbench.harness.episode.run_batch), one env per episode.

The policy lives here, not in the harness process: an exception, a bad action or a hung
``act`` costs one episode. Before every policy call the worker writes a deadline into
memory it shares with the harness (``SharedWatch``); a harness that sees the deadline pass
kills the worker, records the episode as ``policy_error`` and starts a fresh worker. The
same shared memory carries the episode's progress, so a killed episode is recorded with
its steps, depth and errors up to the hang. (A batch is never recorded that way: the pool
reruns a failed batch's episodes unbatched, insertbench.harness.pool.)

Workers start with the ``spawn`` method (a parent holding a GL context hangs fork-started
workers), with one BLAS/OpenMP thread each (the harness runs one worker per core), and call
``torch.set_num_threads(1)`` if the policy imported torch (torch is never imported here
otherwise). Workers ignore Ctrl-C (the harness stops them); a ``SystemExit`` or
``KeyboardInterrupt`` raised by the policy fails its episode. A worker exits when the
harness goes away.
"""

from __future__ import annotations

import signal
import sys
import time
import traceback
from dataclasses import astuple, dataclass, field, fields

from insertbench.gl import RenderingUnavailable
from insertbench.parent_watch import exit_with_parent
from insertbench.harness.episode import Progress, Watch
from insertbench.harness.search_metrics import SearchState

# Shared slots (a multiprocessing RawArray of doubles).
(DEADLINE, PHASE, STEPS, SIM_TIME, DEPTH, LATERAL, PENETRATION, VALID, PROJECTED, WALL_PENETRATION, SLIP_MM,
 SLIP_DEG) = range(12)
SEARCH = slice(12, 12 + len(fields(SearchState)))  # the search measures' state, as its floats
N_SHARED = SEARCH.stop
PHASES = ("idle", "load", "reset", "act", "finished", "reset_batch", "act_batch", "finished_batch")
SINGLE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


@dataclass(frozen=True)
class WorkerConfig:
    policy_target: str  # "package.module:factory"
    checkpoint: str | None = None
    policy_kwargs: dict = field(default_factory=dict)
    step_timeout_s: float = 30.0
    load_timeout_s: float = 600.0
    max_steps: int | None = None
    physics_threads: int = 1  # threads for a batch's physics (insertbench.physics_threads)
    # Put first on the workers' sys.path, as ``python -m`` puts the current directory: an
    # import path of a module beside the user finds it whatever started the harness.
    import_dir: str | None = None


class SharedWatch(Watch):
    """Deadlines and progress in shared memory, read by the harness."""

    def __init__(self, shared, config: WorkerConfig):
        self.shared, self.config = shared, config
        self.progress(Progress())  # not the zeros the array starts as (a zero contact time is a contact)

    def begin(self, phase: str, step: int = 0) -> None:
        limit = self.config.load_timeout_s if phase == "load" else self.config.step_timeout_s
        self.shared[PHASE] = PHASES.index(phase)
        self.shared[STEPS] = step  # the batch's lock-step count when batched (its episodes' progress is not shared)
        self.shared[DEADLINE] = time.monotonic() + limit

    def end(self) -> None:
        self.shared[DEADLINE] = 0.0
        self.shared[PHASE] = 0

    def progress(self, p: Progress) -> None:
        s = self.shared
        s[STEPS], s[SIM_TIME], s[DEPTH], s[LATERAL] = p.steps, p.sim_time_s, p.final_depth_mm, p.lateral_error_mm
        s[PENETRATION], s[VALID], s[PROJECTED] = p.max_penetration_um, float(p.physics_valid), p.n_projected
        s[WALL_PENETRATION], s[SLIP_MM], s[SLIP_DEG] = p.max_wall_penetration_um, p.grasp_slip_mm, p.grasp_slip_deg
        s[SEARCH] = astuple(p.search)


def progress_of(shared) -> Progress:
    """The progress a worker last wrote (the harness reads it after killing the worker)."""
    s = shared
    return Progress(steps=int(s[STEPS]), sim_time_s=s[SIM_TIME], final_depth_mm=s[DEPTH], lateral_error_mm=s[LATERAL],
                    max_penetration_um=s[PENETRATION], max_wall_penetration_um=s[WALL_PENETRATION],
                    grasp_slip_mm=s[SLIP_MM], grasp_slip_deg=s[SLIP_DEG], physics_valid=bool(s[VALID]),
                    n_projected=int(s[PROJECTED]), search=SearchState(*s[SEARCH]))


def phase_of(shared) -> str:
    return PHASES[int(shared[PHASE])]


def build_policy(config: WorkerConfig):
    """(policy, its declared observations, the meta the harness records) from the config's
    factory: what every worker does once, before its first episode (exceptions propagate)."""
    from insertbench.harness.loading import load_factory
    from insertbench.harness.protocol import (check_policy, crop_size_of, is_batched, is_privileged, obs_mode_for,
                                              training_of)

    if config.import_dir is not None and config.import_dir not in sys.path:
        sys.path.insert(0, config.import_dir)
    policy = load_factory(config.policy_target)(config.checkpoint, **config.policy_kwargs)
    observations = check_policy(policy)
    meta = {"observations": list(observations), "privileged": is_privileged(policy),
            "obs_mode": obs_mode_for(observations), "crop_size": crop_size_of(policy),
            "training": training_of(policy), "batched": is_batched(policy)}
    return policy, observations, meta


class JobRunner:
    """Runs the jobs a worker is sent (one episode, or a batch of one task) with one env per
    episode of a batch, kept per task. Shared by the local pool's worker processes and the
    Ray backend's actors (insertbench.harness.ray_backend), so both run an episode alike."""

    def __init__(self, policy, observations: tuple[str, ...], meta: dict, config: WorkerConfig):
        self.policy, self.observations, self.meta, self.config = policy, observations, meta, config
        self.envs: dict[str, list] = {}  # per task, as many envs as the largest batch of it so far

    def run(self, jobs: list, watch, on_done) -> None:
        """Run ``jobs``, ``on_done(record)`` per episode; a batch's failure raises
        ``insertbench.harness.episode.BatchError`` (its unended episodes are rerun unbatched)."""
        from insertbench.harness.episode import run_batch, run_episode
        from insertbench.harness.protocol import make_env

        watch.progress(Progress())  # no stale numbers if this episode dies before its first step
        task_envs = self.envs.setdefault(jobs[0].env_id, [])
        while len(task_envs) < len(jobs):
            task_envs.append(make_env(jobs[0].env_id, self.policy))
        privileged = self.meta["privileged"]
        if len(jobs) == 1:
            on_done(run_episode(task_envs[0], self.policy, jobs[0], self.observations, privileged,
                                max_steps=self.config.max_steps, watch=watch, exits_fail_episode=True))
            return
        run_batch(task_envs[:len(jobs)], self.policy, jobs, self.observations, privileged, on_done=on_done,
                  max_steps=self.config.max_steps, watch=watch, physics_threads=self.config.physics_threads)


def worker_main(conn, shared, config: WorkerConfig) -> None:
    """Entry point of a worker process: messages to the harness are ("ready", meta),
    ("done", record) per episode, ("batch_failed", (keys of the episodes not ended, message)),
    ("load_error", text) and ("error", text); jobs come as a list of EpisodeJob (one
    episode, or a batch of one task), None to stop."""
    exit_with_parent()  # a hung policy would otherwise outlive a killed harness
    # Ctrl-C reaches the whole process group: the harness handles it (keeping the finished
    # episodes) and stops the workers; a KeyboardInterrupt in a worker is then the policy's own.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    watch = SharedWatch(shared, config)
    try:
        watch.begin("load")
        policy, observations, meta = build_policy(config)
        watch.end()
    except Exception:
        conn.send(("load_error", traceback.format_exc()))
        return
    torch_single_thread()
    conn.send(("ready", meta))
    try:
        from insertbench.harness.episode import BatchError

        runner = JobRunner(policy, observations, meta, config)
        while True:
            try:
                jobs = conn.recv()
            except EOFError:
                return
            if jobs is None:
                return
            try:
                runner.run(jobs, watch, lambda rec: conn.send(("done", rec)))
            except BatchError as exc:
                conn.send(("batch_failed", ([job.key for job in exc.jobs], str(exc)[:2000])))
    except (BrokenPipeError, EOFError):
        return
    except RenderingUnavailable as exc:  # its message says what to do; a traceback would bury it
        conn.send(("error", str(exc)))
    except Exception:  # the env or the harness failed, not the policy: stop the run
        conn.send(("error", traceback.format_exc()))


def torch_single_thread() -> None:
    torch = sys.modules.get("torch")
    if torch is None:
        return
    torch.set_num_threads(1)
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:  # already fixed once torch has run parallel work
        pass

