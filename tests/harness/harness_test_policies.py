"""Policies that misbehave on purpose, for the harness tests (importable by spawned workers:
pytest puts this folder on sys.path and workers inherit it)."""

from __future__ import annotations

import os
import signal
import time

import numpy as np


class Misbehaving:
    """Holds the start pose, then from step ``at_step`` on does what ``plan`` says for the
    task (keyed by the id without ``InsertBench/``): ``raise``, ``nan``, ``shape`` (a (7,)
    action), ``hang``, ``exit`` (the process dies), ``terminated`` (the process gets SIGTERM,
    as from a user's ``kill``), ``sys_exit`` (raises SystemExit), ``interrupt`` (raises
    KeyboardInterrupt) or ``ok``. With ``check_torch`` it imports
    torch when built and returns NaN if torch would run more than one thread; ``training``
    is its declared training record."""

    observations = ("ee_pose",)

    def __init__(self, plan: dict, at_step: int = 3, check_torch: bool = False, training: dict | None = None):
        self.plan, self.at_step = plan, at_step
        self.training = training  # how it was "trained" (protocol): results record it
        self.torch = None
        if check_torch:
            import torch

            self.torch = torch

    def reset(self, task_info) -> None:
        self.mode = self.plan.get(task_info.env_id.split("/")[1], "ok")
        self.steps = 0
        if self.mode == "raise_in_reset":
            raise KeyError("no such checkpoint entry")

    def act(self, obs):
        self.steps += 1
        if self.steps >= self.at_step:
            if self.mode == "raise":
                raise RuntimeError("deliberate failure")
            if self.mode == "nan":
                return np.full(9, np.nan)
            if self.mode == "shape":
                return np.zeros(7)
            if self.mode == "hang":
                time.sleep(3600)
            if self.mode == "exit":
                os._exit(7)
            if self.mode == "terminated":
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(3600)  # the signal ends the process before this returns
            if self.mode == "sys_exit":
                raise SystemExit(0)
            if self.mode == "interrupt":
                raise KeyboardInterrupt
        if self.torch is not None and self.torch.get_num_threads() != 1:
            return np.full(9, np.nan)
        return obs["ee_pose"]


def misbehaving(checkpoint=None, **kwargs) -> Misbehaving:
    return Misbehaving(**kwargs)


class Recorder:
    """Records what it is given; holds the start pose (so it needs ``ee_pose``)."""

    def __init__(self, observations=("ee_pose",), privileged=False):
        self.observations, self.privileged = tuple(observations), privileged
        self.seen, self.task_infos = [], []

    def reset(self, task_info) -> None:
        self.task_infos.append(task_info)

    def act(self, obs):
        self.seen.append(obs)
        return obs["ee_pose"]


class ImageChecker:
    """Declares an RGBD crop and the goal image (and with ``crop_size`` its size); returns NaN
    (a policy_error) unless it gets exactly those keys, at the crop size (default 96), and the
    goal in task_info."""

    observations = ("ee_pose", "rgb", "goal_rgb")

    def __init__(self, crop_size=None):
        self.crop_size = crop_size
        self.shape = (crop_size or 96, crop_size or 96, 3)

    def reset(self, task_info) -> None:
        goal = task_info.goal.get("goal_rgb")
        self.ok = (task_info.obs_mode == "pose+rgbd" and goal is not None and goal.shape == self.shape
                   and goal.std() > 1)

    def act(self, obs):
        ok = self.ok and set(obs) == set(self.observations) and obs["rgb"].shape == self.shape
        return obs["ee_pose"] if ok else np.full(9, np.nan)


def image_checker(checkpoint=None, crop_size=None) -> ImageChecker:
    return ImageChecker(crop_size)


class BatchedJitter:
    """The batched protocol (and the plain one, as its batch of one): each episode's own
    random walk of 2 mm steps around its first observed ``ee_pose``, from a generator seeded
    by its ``task_info.seed``, so batched and unbatched runs act alike. With ``end_after``
    an episode is finished after ``end_after + policy_seed % 3`` steps (batch members end at
    different times). ``fail`` ("raise" or "hang") happens on the ``fail_at``-th
    ``act_batch`` call of a batch of more than one: an unbatched rerun goes through."""

    observations = ("ee_pose",)

    def __init__(self, fail: str | None = None, fail_at: int = 3, end_after: int | None = None):
        self.fail, self.fail_at, self.end_after = fail, fail_at, end_after

    def reset(self, task_info) -> None:
        self.reset_batch([task_info])

    def act(self, obs):
        return self.act_batch([obs])[0]

    def finished(self) -> bool:
        return self.finished_batch()[0]

    def reset_batch(self, task_infos) -> None:
        self.rngs = [np.random.default_rng(t.seed) for t in task_infos]
        self.ends = [None if self.end_after is None else self.end_after + t.seed % 3 for t in task_infos]
        self.starts, self.steps, self.calls = [None] * len(task_infos), [0] * len(task_infos), 0

    def act_batch(self, observations):
        self.calls += 1
        if len(self.rngs) > 1 and self.calls == self.fail_at:
            if self.fail == "raise":
                raise RuntimeError("deliberate batch failure")
            if self.fail == "hang":
                time.sleep(3600)
        actions = np.full((len(observations), 9), np.nan)
        for i, obs in enumerate(observations):
            if obs is None:
                continue
            if self.starts[i] is None:
                self.starts[i] = np.array(obs["ee_pose"], dtype=float)
            actions[i] = self.starts[i]
            actions[i, :3] += self.rngs[i].normal(0.0, 0.002, 3)
            self.steps[i] += 1
        return actions

    def finished_batch(self):
        return [end is not None and steps >= end for end, steps in zip(self.ends, self.steps)]


def batched_jitter(checkpoint=None, **kwargs) -> BatchedJitter:
    return BatchedJitter(**kwargs)
