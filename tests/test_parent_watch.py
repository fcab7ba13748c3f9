"""A command a run started ends when the run dies, even by SIGKILL (insertbench.parent_watch):
left running, it would write into the run's folder while a --resume redoes its work."""

import os
import signal
import subprocess
import sys
import time

from insertbench.harness.backends import Command, LocalBackend
from insertbench.parent_watch import PARENT_PID_ENV

# The run: starts a command that, like `insertbench ...` (cli.main), watches the run through
# PARENT_PID_ENV, prints the command's pid, then waits to be killed.
COMMAND = ("from insertbench.parent_watch import exit_with_launcher; import time; exit_with_launcher(); "
           "time.sleep(60)")
RUN = ("import os, subprocess, sys, time; from insertbench.parent_watch import PARENT_PID_ENV; "
       f"p = subprocess.Popen([sys.executable, '-c', {COMMAND!r}], env={{**os.environ, PARENT_PID_ENV: str(os.getpid())}}); "
       "print(p.pid, flush=True); time.sleep(60)")


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"  # a zombie has exited
    except FileNotFoundError:
        return False


def test_a_command_exits_when_its_run_is_killed():
    run = subprocess.Popen([sys.executable, "-c", RUN], stdout=subprocess.PIPE, text=True)
    command = int(run.stdout.readline())
    time.sleep(1.5)  # the command is up and watching
    assert _alive(command)
    run.send_signal(signal.SIGKILL)  # no finally, no handler: only the watch can end the command
    run.wait()
    deadline = time.monotonic() + 10
    while _alive(command) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(command)


def test_the_local_backend_names_itself_to_its_commands():
    out = {}
    probe = ("import os; from insertbench.parent_watch import PARENT_PID_ENV; print(os.environ[PARENT_PID_ENV])")
    LocalBackend(1).run_commands([Command("probe", ("-c", probe))], lambda c, r: out.setdefault("tail", r.output_tail))
    assert out["tail"].split() == [str(os.getpid())]
    assert PARENT_PID_ENV not in os.environ
