"""Where the harness's work runs: evaluation episodes, and the commands a reproduction fans
out (trainings, demonstrations).

A backend has two jobs:

- ``run_episodes(config, jobs, batch_size, on_ready, on_result)``: every episode job, with
  the isolation guarantees of docs/harness.md (a policy that raises, hangs past the step
  timeout or kills its process costs only its episode; a failed batch is rerun unbatched);
  ``on_ready(meta)`` once per started worker, ``on_result(record)`` once per job, in the
  caller's process;
- ``run_commands(commands, on_done)``: each ``Command`` (an argument list for a Python
  subprocess) on one CPU, ``on_done(command, CommandResult)`` as each ends.

Two backends: ``local`` (``LocalBackend``: the process pool of insertbench.harness.pool, and
subprocesses on this machine) and ``ray`` (insertbench.harness.ray_backend: Ray actors and
tasks on a Ray cluster; the ``ray`` extra). Both give bit-identical episode records, apart
from the timings (``TIMING_FIELDS``), for the same seeds. ``insertbench.harness.runner.make_backend``
makes one by name.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from insertbench.harness.worker import SINGLE_THREAD_ENV, WorkerConfig
from insertbench.parent_watch import PARENT_PID_ENV

BACKENDS = ("local", "ray")
OUTPUT_TAIL = 4000  # characters of a failed command's output kept for its error message


@dataclass(frozen=True, eq=False)  # each command is its own (they key the results)
class Command:
    """A Python subprocess: ``python <argv...>``, labelled for the progress display."""

    label: str
    argv: tuple[str, ...]  # after "python", e.g. ("-m", "insertbench", "train", ...)
    env: dict = field(default_factory=dict)  # environment variables set for it


@dataclass(frozen=True)
class CommandResult:
    returncode: int
    seconds: float
    output_tail: str  # the last OUTPUT_TAIL characters of stdout and stderr together


class Backend:
    name = "backend"

    def run_episodes(self, config: WorkerConfig, jobs: list, batch_size: int,
                     on_ready: Callable[[dict], None], on_result: Callable[[dict], None]) -> None:
        raise NotImplementedError

    def run_commands(self, commands: list[Command], on_done: Callable[[Command, CommandResult], None]) -> None:
        raise NotImplementedError

    def close(self) -> None:
        pass


def command_env(extra: dict) -> dict:
    """The environment of a command: this one, with one BLAS/OpenMP thread unless set, and
    the command's own variables."""
    return {**SINGLE_THREAD_ENV, **os.environ, **extra}


def run_command(argv: tuple[str, ...], env: dict) -> CommandResult:
    """Run ``python <argv>`` to its end (the Ray backend's tasks call this on their node)."""
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, *argv], capture_output=True, text=True, env=command_env(env))
    return CommandResult(proc.returncode, time.monotonic() - t0, (proc.stdout + proc.stderr)[-OUTPUT_TAIL:])


class LocalBackend(Backend):
    """``workers`` worker processes for episodes (insertbench.harness.pool.WorkerPool), and as
    many subprocesses at a time for commands."""

    name = "local"

    def __init__(self, workers: int):
        if workers < 1:
            raise ValueError(f"need at least one worker, got {workers}")
        self.workers = workers

    def run_episodes(self, config, jobs, batch_size, on_ready, on_result) -> None:
        from insertbench.harness.pool import WorkerPool

        WorkerPool(config, self.workers, batch_size).run(jobs, on_ready, on_result)

    def run_commands(self, commands, on_done) -> None:
        queue, running = list(commands), []  # running: (command, Popen, start, output file)
        try:
            while queue or running:
                while queue and len(running) < self.workers:
                    cmd = queue.pop(0)
                    log = _TempOutput()
                    # The command exits if this run dies (parent_watch): a SIGKILL skips the finally below.
                    env = {**command_env(cmd.env), PARENT_PID_ENV: str(os.getpid())}
                    proc = subprocess.Popen([sys.executable, *cmd.argv], stdout=log.file, stderr=subprocess.STDOUT,
                                            env=env)
                    running.append((cmd, proc, time.monotonic(), log))
                time.sleep(0.2)
                for item in [r for r in running if r[1].poll() is not None]:
                    running.remove(item)
                    cmd, proc, t0, log = item
                    on_done(cmd, CommandResult(proc.returncode, time.monotonic() - t0, log.tail()))
        finally:  # interrupted: no command outlives the run (each resumes where it stopped)
            for _, proc, _, log in running:
                proc.kill()
                proc.wait()
                log.tail()


class _TempOutput:
    """A command's combined output, in an unnamed temporary file (no pipe to fill up)."""

    def __init__(self):
        import tempfile

        self.file = tempfile.TemporaryFile(mode="w+")

    def tail(self) -> str:
        self.file.seek(0)
        text = self.file.read()
        self.file.close()
        return text[-OUTPUT_TAIL:]
