"""Step several InsertionEnvs together, their physics on parallel threads.

``PhysicsThreads(n).step(envs, actions)`` returns what ``[env.step(a) for env, a in
zip(envs, actions)]`` returns, bit for bit, sooner. One control step of an env is three
phases (``InsertionEnv.step``):

1. for each env in turn, the Python before the physics (``begin_step``: action check,
   projection, IK, servo targets) and the copy of its state into its rollout's inputs
   (``monitor.prepare``); its substeps then go to the thread pool at once;
2. MuJoCo runs each env's substeps (``monitor.simulate``: one ``mujoco.rollout`` call on the
   env's own MjData) without holding the GIL, so one env's physics overlaps the others'
   Python and the other envs' physics;
3. for each env in turn, as its physics is done, the Python after it
   (``monitor.fold_simulated``, then ``end_step``: state, perception, outcome).

The Python phases run in the calling thread, in env order (a renderer's GL context belongs
to the thread that made it), and each env runs its own code on its own MjData, so the
results do not depend on the thread count. ``step`` returns, or raises, only once no thread
is running any of its envs' physics. Used by insertbench.vector_env and by the harness's
lock-step batches (insertbench.harness.episode.run_batch).
"""

from __future__ import annotations

import numbers
import os
from concurrent.futures import Future, ThreadPoolExecutor


def available_cpus() -> int:
    """CPUs this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def check_count(name: str, value) -> int:
    """``value`` as an int, or ValueError unless it is a positive whole number."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{name} must be a positive whole number, got {value!r}")
    return int(value)


class PhysicsThreads:
    """``nthread`` threads for the envs' physics (1: everything in the calling thread)."""

    def __init__(self, nthread: int):
        self.nthread = check_count("nthread", nthread)
        self._pool = ThreadPoolExecutor(self.nthread, thread_name_prefix="insertbench-physics") \
            if self.nthread > 1 else None

    def step(self, envs: list, actions) -> list[tuple]:
        """One control step of each unwrapped ``InsertionEnv`` of ``envs`` with its action:
        a list of ``(obs, reward, terminated, truncated, info)``, one per env."""
        if len(envs) != len(actions):
            raise ValueError(f"one action per env: {len(envs)} envs, {len(actions)} actions")
        physics: list[Future | None] = []
        try:
            for env, action in zip(envs, actions):
                env.begin_step(action)
                env.monitor.prepare(env.model, env.data, env.physics.n_substeps)
                physics.append(self._pool.submit(env.monitor.simulate) if self._pool else None)
            results = []
            for env, future in zip(envs, physics):
                if future is None:
                    env.monitor.simulate()
                else:
                    future.result()
                env.monitor.fold_simulated()
                results.append(env.end_step())
            return results
        finally:  # after an error too: no thread may go on with an env's physics
            for future in physics:
                if future is not None:
                    future.exception()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    def __enter__(self) -> "PhysicsThreads":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
