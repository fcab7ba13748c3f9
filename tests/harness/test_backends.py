"""The local backend's commands: each runs in its own process with its variables, at most
``workers`` at a time, and its exit code and output come back; and backends by name."""

import pytest

from insertbench.harness.backends import Command, LocalBackend
from insertbench.harness.runner import make_backend


def _commands():
    probe = "import os, sys, time; time.sleep(0.3); print(os.environ['PROBE'], os.environ['OMP_NUM_THREADS']); sys.exit({})"
    return [Command(f"c{i}", ("-c", probe.format(i % 2)), env={"PROBE": f"value-{i}"}) for i in range(3)]


def test_local_commands_run_with_their_environment_and_report_their_exit():
    done = {}
    LocalBackend(2).run_commands(_commands(), lambda cmd, result: done.setdefault(cmd.label, result))
    assert sorted(done) == ["c0", "c1", "c2"]
    assert [done[c].returncode for c in ("c0", "c1", "c2")] == [0, 1, 0]
    assert done["c2"].output_tail.split() == ["value-2", "1"]  # its own variable; one BLAS thread
    assert all(r.seconds >= 0.3 for r in done.values())


def test_an_error_in_on_done_stops_the_commands_still_running():
    started = []

    def on_done(cmd, result):
        started.append(cmd.label)
        raise RuntimeError("stop")

    with pytest.raises(RuntimeError, match="stop"):
        LocalBackend(1).run_commands(_commands(), on_done)
    assert started == ["c0"]  # the others never ran


def test_backends_by_name():
    assert make_backend("local", 3).workers == 3
    with pytest.raises(ValueError, match="needs --backend ray"):
        make_backend("local", 2, address="head:6379")
    with pytest.raises(ValueError, match="unknown backend"):
        make_backend("dask", 2)


def test_the_core_never_imports_ray():
    import subprocess
    import sys

    code = ("import sys, insertbench.cli, insertbench.harness.runner, insertbench.reproduce.pipeline; "
            "print('ray' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
