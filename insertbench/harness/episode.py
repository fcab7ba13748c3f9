"""One evaluation episode of a policy in an env, as a record (the results file's episode).

The policy's mistakes end the episode, never the run: an exception in ``reset`` or
``act``, or an action that is not a finite (9,) pose with a valid R6D, is recorded as
failure class ``policy_error`` with its message. (A per-step timeout is the worker's job:
a hung ``act`` cannot be interrupted from inside, insertbench.harness.worker.)
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from insertbench import se3
from insertbench.env import FAILURE_CLASSES as ENV_FAILURE_CLASSES
from insertbench.env import InsertionEnv
from insertbench.harness.protocol import GOAL_KEYS, PRIVILEGED_INFO_KEY, TaskInfo, has_finished
from insertbench.harness.search_metrics import SearchState, advance_on, measures
from insertbench.harness.seeds import episode_seeds
from insertbench.physics_threads import PhysicsThreads, check_count

FAILURE_CLASSES = ENV_FAILURE_CLASSES + ("policy_error",)
TIMING_FIELDS = ("wall_s", "policy_s")  # wall-clock measurements: differ between identical runs


@dataclass(frozen=True)
class EpisodeJob:
    """Which episode to run: task, split, index in the split's seed list, and its seeds."""

    env_id: str
    split: str
    index: int
    seed: int  # env.reset(seed=)
    policy_seed: int  # TaskInfo.seed
    batch_fallback: str | None = None  # why this episode is rerun unbatched after its batch failed

    @classmethod
    def of(cls, env_id: str, split: str, index: int, salt: str | None = None) -> EpisodeJob:
        """Episode ``index`` of ``split`` on the harness's seeds (public without a salt)."""
        seeds = episode_seeds(split, index, salt)
        return cls(env_id, split, index, seeds.env_seed, seeds.policy_seed)

    @property
    def key(self) -> tuple[str, str, int]:
        return (self.env_id, self.split, self.index)


@dataclass
class Progress:
    """The episode so far, as the last ``info`` says (enough to record a killed episode)."""

    steps: int = 0
    sim_time_s: float = 0.0
    final_depth_mm: float = float("nan")
    lateral_error_mm: float = float("nan")
    max_penetration_um: float = 0.0
    max_wall_penetration_um: float = 0.0
    grasp_slip_mm: float = 0.0
    grasp_slip_deg: float = 0.0
    physics_valid: bool = True
    n_projected: int = 0
    search: SearchState = field(default_factory=SearchState)  # the tip after first contact (search_metrics)

    @classmethod
    def from_dict(cls, d: dict) -> "Progress":
        """The inverse of ``dataclasses.asdict``."""
        return cls(**(d | {"search": SearchState(**d["search"])}))

    def update(self, steps: int, info: dict) -> None:
        self.steps, self.sim_time_s = steps, float(info["sim_time_s"])
        self.final_depth_mm = float(info["insertion_depth_mm"])
        self.lateral_error_mm = float(info["lateral_error_mm"])
        self.max_penetration_um = float(info["max_penetration_um"])
        self.max_wall_penetration_um = float(info["max_wall_penetration_um"])
        self.grasp_slip_mm, self.grasp_slip_deg = float(info["grasp_slip_mm"]), float(info["grasp_slip_deg"])
        self.physics_valid = bool(info["physics_valid"])
        self.n_projected = int(info["n_projected"])
        self.search = advance_on(self.search, info)


class Watch:
    """Hooks around every policy call and step; the worker's version enforces the timeout."""

    def begin(self, phase: str, step: int) -> None:  # phase: "reset" or "act"
        pass

    def end(self) -> None:
        pass

    def progress(self, progress: Progress) -> None:
        pass


class PolicyError(Exception):
    pass


def record(job: EpisodeJob, progress: Progress, *, success: bool, failure_class: str | None,
           failure_message: str | None, success_time_s: float | None, wall_s: float, policy_s: float) -> dict:
    """The results file's episode record."""
    if failure_class is not None and failure_class not in FAILURE_CLASSES:
        raise ValueError(f"unknown failure class {failure_class!r}")
    end_s = progress.sim_time_s if success_time_s is None else success_time_s
    return {"env_id": job.env_id, "split": job.split, "index": job.index, "seed": job.seed,
            "policy_seed": job.policy_seed, "success": bool(success), "failure_class": failure_class,
            "failure_message": failure_message, "steps": progress.steps, "sim_time_s": progress.sim_time_s,
            "success_time_s": success_time_s, "final_depth_mm": _finite_or_none(progress.final_depth_mm),
            "lateral_error_mm": _finite_or_none(progress.lateral_error_mm),
            "max_penetration_um": progress.max_penetration_um,
            "max_wall_penetration_um": progress.max_wall_penetration_um, "grasp_slip_mm": progress.grasp_slip_mm,
            "grasp_slip_deg": progress.grasp_slip_deg, "physics_valid": progress.physics_valid,
            "n_projected": progress.n_projected, "batch_fallback": job.batch_fallback,
            **measures(progress.search, end_s), "wall_s": wall_s, "policy_s": policy_s}


def check_action(action, shape: tuple[int, ...]) -> np.ndarray:
    """The action as a float64 array, or PolicyError saying what is wrong with it."""
    if action is None:
        raise PolicyError("act() returned None instead of an action")
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise PolicyError(f"action is not numeric ({type(action).__name__}): {exc}") from None
    if a.shape != shape:
        raise PolicyError(f"action has shape {a.shape}, expected {shape}")
    if not np.all(np.isfinite(a)):
        raise PolicyError(f"action contains NaN or inf: {np.array2string(a, precision=4)}")
    try:
        se3.pose9_to_pose(a)
    except ValueError as exc:
        raise PolicyError(f"action is not a pose: {exc}") from None
    return a


def run_episode(env, policy, job: EpisodeJob, observations: tuple[str, ...], privileged: bool,
                max_steps: int | None = None, watch: Watch | None = None, exits_fail_episode: bool = False) -> dict:
    """Run ``policy`` for one episode of ``env`` (a gymnasium.make'd InsertBench env whose
    obs_mode provides ``observations``) and return its record. ``exits_fail_episode``: a
    ``SystemExit`` or ``KeyboardInterrupt`` out of the policy is its ``policy_error`` too (in
    a worker, which ignores Ctrl-C, only the policy can raise them); otherwise they propagate."""
    watch = watch or Watch()
    t0 = time.perf_counter()
    policy_s = 0.0
    base = env.unwrapped
    obs, info = env.reset(seed=job.seed, options={"split": job.split})
    progress = Progress()
    progress.update(0, info)
    watch.progress(progress)
    shape = env.action_space.shape

    def call(phase, fn, *args):
        nonlocal policy_s
        watch.begin(phase, progress.steps)
        t = time.perf_counter()
        try:
            return fn(*args)
        except Exception as exc:  # the policy's failure, not the run's
            raise PolicyError(f"{phase}() raised {_describe(exc)}") from exc
        except (SystemExit, KeyboardInterrupt) as exc:
            if not exits_fail_episode:
                raise
            raise PolicyError(f"{phase}() raised {_describe(exc)}: a policy must not end the worker process "
                              "(return an action, or raise an Exception to fail the episode)") from exc
        finally:
            policy_s += time.perf_counter() - t
            watch.end()

    def done(**kwargs):
        return record(job, progress, wall_s=time.perf_counter() - t0, policy_s=policy_s, **kwargs)

    try:
        call("reset", policy.reset, _task_info(env, job, obs, observations))
        while True:
            action = check_action(call("act", policy.act, _view(obs, info, observations, privileged)), shape)
            obs, _, terminated, truncated, info = env.step(action)
            progress.update(progress.steps + 1, info)
            watch.progress(progress)
            if terminated or truncated:
                return done(success=bool(info["is_success"]), failure_class=info["failure_class"],
                            failure_message=None, success_time_s=info["success_time_s"])
            if call("finished", has_finished, policy):
                return done(success=False, failure_class=base.failure_class_now(), success_time_s=None,
                            failure_message=f"ended by the policy at {progress.sim_time_s:.2f} s")
            if max_steps is not None and progress.steps >= max_steps:
                return done(success=False, failure_class="timeout", success_time_s=None,
                            failure_message=f"stopped by the harness at max_steps={max_steps}")
    except PolicyError as exc:
        return done(success=False, failure_class="policy_error", failure_message=str(exc)[:2000],
                    success_time_s=None)


class BatchError(Exception):
    """A batched policy call raised or returned no (B, 9) array: ``jobs``, the batch's
    episodes that had not ended, are to be rerun unbatched."""

    def __init__(self, message: str, jobs: list[EpisodeJob]):
        super().__init__(message)
        self.jobs = jobs


def run_batch(envs: list, policy, jobs: list[EpisodeJob], observations: tuple[str, ...], privileged: bool,
              on_done: Callable[[dict], None], max_steps: int | None = None, watch: Watch | None = None,
              physics_threads: int = 1) -> None:
    """Run the episodes ``jobs`` in lock-step, ``jobs[i]`` in ``envs[i]`` (one task), with
    one ``act_batch`` call per step for the episodes not yet ended; ``on_done(record)`` as
    each ends, the same record ``run_episode`` gives (per episode: its own env seed and
    policy seed, and the same end conditions in the same order). ``wall_s`` is the batch's
    time until the episode ended, ``policy_s`` its share of each batched call. Raises
    ``BatchError`` with the episodes not yet ended when a batched call fails.

    Between policy calls the envs step together, their physics on ``physics_threads``
    threads (insertbench.physics_threads; at most one per env, 1: all in this thread): the
    records do not depend on it. The envs are ``gymnasium.make``'s (``time_limit_of``)."""
    if len(envs) != len(jobs) or not jobs or len({job.env_id for job in jobs}) != 1:
        raise ValueError(f"a batch needs one env per episode, all of one task, got {len(envs)} envs for "
                         f"{[job.key for job in jobs]}")
    check_count("physics_threads", physics_threads)
    limits = [time_limit_of(env) for env in envs]
    bases = [env.unwrapped for env in envs]  # stepped in phases (insertbench.physics_threads)
    watch = watch or Watch()
    t0 = time.perf_counter()
    n, steps = len(jobs), 0
    shape = envs[0].action_space.shape
    started = [env.reset(seed=job.seed, options={"split": job.split}) for env, job in zip(envs, jobs)]
    obs, infos = [o for o, _ in started], [info for _, info in started]
    progress = [Progress() for _ in jobs]
    for p, info in zip(progress, infos):
        p.update(0, info)
    policy_s = [0.0] * n
    active = list(range(n))

    def call(phase, fn, *args):
        watch.begin(phase, steps)
        t = time.perf_counter()
        try:
            return fn(*args)
        except (Exception, SystemExit, KeyboardInterrupt) as exc:  # the policy's failure (workers ignore
            # Ctrl-C, so an exit here is the policy's own): its episodes are rerun unbatched
            raise BatchError(f"{phase}() raised {_describe(exc)}", [jobs[i] for i in active]) from exc
        finally:
            share = (time.perf_counter() - t) / len(active)
            for i in active:
                policy_s[i] += share
            watch.end()

    def end(i, **kwargs):
        active.remove(i)
        on_done(record(jobs[i], progress[i], wall_s=time.perf_counter() - t0, policy_s=policy_s[i], **kwargs))

    call("reset_batch", policy.reset_batch, [_task_info(env, job, o, observations)
                                             for env, job, o in zip(envs, jobs, obs)])
    finished_batch = getattr(policy, "finished_batch", None)
    with PhysicsThreads(min(physics_threads, n)) as physics:
        while active:
            views = [_view(obs[i], infos[i], observations, privileged) if i in active else None for i in range(n)]
            actions = call("act_batch", policy.act_batch, views)
            try:
                actions = np.asarray(actions, dtype=np.float64)
            except (TypeError, ValueError):
                actions = None
            if actions is None or actions.shape != (n, *shape):
                got = "no array" if actions is None else f"shape {actions.shape}"
                raise BatchError(f"act_batch() returned {got}, expected {(n, *shape)}", [jobs[i] for i in active])
            steps += 1
            checked = {}  # per active episode: its action, or why it is not one
            for i in active:
                try:
                    checked[i] = check_action(actions[i], shape)
                except PolicyError as exc:
                    checked[i] = exc
            moving = [i for i in active if not isinstance(checked[i], PolicyError)]
            stepped = dict(zip(moving, physics.step([bases[i] for i in moving], [checked[i] for i in moving])))
            for i in list(active):  # in episode order, as one env after another would end them
                if i not in stepped:
                    end(i, success=False, failure_class="policy_error", failure_message=str(checked[i])[:2000],
                        success_time_s=None)
                    continue
                obs[i], _, terminated, truncated, infos[i] = stepped[i]
                truncated = truncated or (limits[i] is not None and steps >= limits[i])  # gymnasium's TimeLimit
                progress[i].update(steps, infos[i])
                if terminated or truncated:
                    end(i, success=bool(infos[i]["is_success"]), failure_class=infos[i]["failure_class"],
                        failure_message=None, success_time_s=infos[i]["success_time_s"])
            if callable(finished_batch) and active:
                flags = call("finished_batch", finished_batch)
                for i in list(active):
                    if flags[i]:
                        end(i, success=False, failure_class=bases[i].failure_class_now(),
                            success_time_s=None, failure_message=f"ended by the policy at {progress[i].sim_time_s:.2f} s")
            if max_steps is not None and steps >= max_steps:
                for i in list(active):
                    end(i, success=False, failure_class="timeout", success_time_s=None,
                        failure_message=f"stopped by the harness at max_steps={max_steps}")


# Wrappers whose step run_batch can stand in for while it steps the InsertionEnv's phases itself.
_PASS_THROUGH_WRAPPERS = (gym.wrappers.OrderEnforcing, gym.wrappers.PassiveEnvChecker)


def time_limit_of(env) -> int | None:
    """The step limit of ``env``'s ``TimeLimit`` wrappers (None without one); ValueError for
    any other wrapper than ``gymnasium.make``'s (``OrderEnforcing``, ``PassiveEnvChecker``)
    around an ``InsertionEnv``: ``run_batch`` steps the env's phases, bypassing their ``step``."""
    limit, layer = None, env
    while isinstance(layer, gym.Wrapper):
        if isinstance(layer, gym.wrappers.TimeLimit):
            limit = layer._max_episode_steps if limit is None else min(limit, layer._max_episode_steps)
        elif not isinstance(layer, _PASS_THROUGH_WRAPPERS):
            raise ValueError(f"run_batch steps the InsertionEnv itself and cannot apply the wrapper "
                             f"{type(layer).__name__} of {env}: give it gymnasium.make's envs")
        layer = layer.env
    if not isinstance(layer, InsertionEnv):
        raise ValueError(f"run_batch needs InsertionEnvs, got {env}")
    return limit


def _task_info(env, job: EpisodeJob, obs: dict, observations: tuple[str, ...]) -> TaskInfo:
    base = env.unwrapped
    return TaskInfo(env_id=job.env_id, split=job.split, control_hz=base.control_hz, obs_mode=base.obs_mode,
                    action_space=env.action_space, seed=job.policy_seed,
                    goal={k: obs[k] for k in GOAL_KEYS if k in observations})


def _view(obs: dict, info: dict, observations: tuple[str, ...], privileged: bool) -> dict:
    """What the policy sees: its declared keys, and ``info`` if it is privileged."""
    out = {k: obs[k] for k in observations}
    if privileged:
        out[PRIVILEGED_INFO_KEY] = info
    return out


def _describe(exc: BaseException) -> str:
    """``Type: message (at file:line in function)`` of the innermost frame."""
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" (at {frames[-1].filename}:{frames[-1].lineno} in {frames[-1].name})" if frames else ""
    return f"{type(exc).__name__}: {exc}{where}"


def _finite_or_none(x: float) -> float | None:
    return x if np.isfinite(x) else None
