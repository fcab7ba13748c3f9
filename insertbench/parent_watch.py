"""Processes that end with the process that started them.

A harness worker or a command of ``insertbench reproduce`` left running after its run was
killed (SIGKILL, a scheduler's SIGTERM, a closed terminal) would go on writing into the run's
folder while a ``--resume`` of it starts the same work again; each watches its parent and
exits once it is gone.
"""

from __future__ import annotations

import os
import threading
import time

# Set by LocalBackend for the commands it starts: the pid of the run they belong to.
PARENT_PID_ENV = "INSERTBENCH_PARENT_PID"
POLL_S = 0.5


def exit_with_parent(parent: int | None = None) -> None:
    """Exit (status 3) once ``parent`` (default: this process's parent now) is no longer
    this process's parent; checked every ``POLL_S`` on a daemon thread (portable, unlike
    Linux's PR_SET_PDEATHSIG)."""
    parent = os.getppid() if parent is None else parent

    def watch():
        while os.getppid() == parent:
            time.sleep(POLL_S)
        os._exit(3)

    threading.Thread(target=watch, daemon=True, name="exit-with-parent").start()


def exit_with_launcher() -> None:
    """In a command a run started (``PARENT_PID_ENV`` set): exit with that run. The variable
    is removed, so that this command's own children are not tied to the run."""
    pid = os.environ.pop(PARENT_PID_ENV, None)
    if pid is not None:
        exit_with_parent(int(pid))
