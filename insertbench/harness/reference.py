"""The reference policies, registered as entry points (pyproject.toml) like anyone's:

=============  ==========  ==================================================================
name           privileged  what it does
=============  ==========  ==================================================================
``scripted``   yes         insertbench.expert.ScriptedExpert on the true poses in ``info``
``pose-servo`` no          insertbench.expert.PoseServo: the expert's logic and gains on
                           PoseDP's observation keys (estimated poses, calibration,
                           encoders; no F/T, no ``info``)
``blind-push`` no          insertbench.expert.BlindPush on the observed ``ee_pose``: push
                           straight down from the start, never looking at the target;
                           finished once the hand has come to rest (``rest_s``)
``random``     no          a bounded random walk of the commanded pose around the start,
                           for ``duration_s`` of simulated time
=============  ==========  ==================================================================

Both baselines end their episodes (``finished()``, insertbench.harness.protocol) when they
have nothing left to try, instead of waiting out the 30 s time limit: a blind push at rest
stays at rest, so the result is the same and the run is several times faster.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from insertbench import se3
from insertbench.expert import BlindPush, ExpertConfig, Percept, PoseServo, ScriptedExpert
from insertbench.harness.executor import RelPoseExecutor
from insertbench.harness.protocol import PRIVILEGED_INFO_KEY, TaskInfo
from insertbench.tasks import make_spec, registered_ids


class ScriptedPolicy:
    """The privileged scripted expert behind the policy protocol."""

    observations = ()
    privileged = True

    def __init__(self, config: ExpertConfig = ExpertConfig()):
        self.config = config
        self._expert: ScriptedExpert | None = None

    def reset(self, task_info: TaskInfo) -> None:
        self._expert = ScriptedExpert(task_info.control_hz, self.config)

    def act(self, obs: dict) -> np.ndarray:
        return self._expert.act(obs[PRIVILEGED_INFO_KEY])


class PoseServoPolicy:
    """The expert's logic on what PoseDP observes (insertbench.expert.PoseServo). The seat
    depth d_nom comes from the task (its drawing), as a policy trained on it knows it."""

    observations = RelPoseExecutor.observations
    privileged = False

    def __init__(self, config: ExpertConfig = ExpertConfig()):
        self.config = config
        self._servo: PoseServo | None = None

    def reset(self, task_info: TaskInfo) -> None:
        ids = registered_ids()
        if task_info.env_id not in ids:
            raise ValueError(f"pose-servo knows the registered tasks only, not {task_info.env_id!r}")
        self._depth_goal_mm = make_spec(**ids[task_info.env_id]).insertion_depth_mm
        self._servo = PoseServo(task_info.control_hz, self.config)

    def act(self, obs: dict) -> np.ndarray:
        return self._servo.act_on(Percept.from_observation(obs, self._depth_goal_mm))


class BlindPushPolicy:
    """The blind straight-down push on what the encoders report (``ee_pose``)."""

    observations = ("ee_pose",)
    privileged = False

    def __init__(self, speed_mm_s: float = 10.0, rest_s: float = 1.5, rest_mm: float = 2.0):
        # At rest = moved less than rest_mm in rest_s: well below the push speed, and well above
        # the wander of the reported ee_pose (repeatability, about 0.3 mm).
        self.speed_mm_s, self.rest_s, self.rest_mm = speed_mm_s, rest_s, rest_mm
        self._push: BlindPush | None = None

    def reset(self, task_info: TaskInfo) -> None:
        self._push = BlindPush(task_info.control_hz, speed_mm_s=self.speed_mm_s)
        self._rest_steps = max(1, int(round(self.rest_s * task_info.control_hz)))
        self._heights: list[float] = []

    def act(self, obs: dict) -> np.ndarray:
        T_b_e = se3.pose9_to_pose(obs["ee_pose"])
        self._heights.append(float(T_b_e[2, 3]))
        return self._push.act({"T_base_ee": T_b_e})

    def finished(self) -> bool:
        """The hand has moved less than ``rest_mm`` over the last ``rest_s``: blocked."""
        recent = self._heights[-self._rest_steps - 1:]
        return len(recent) > self._rest_steps and (max(recent) - min(recent)) * 1e3 < self.rest_mm


@dataclass(frozen=True)
class RandomWalkConfig:
    step_mm: float = 1.0  # per-axis standard deviation of a position increment per control step
    step_deg: float = 0.5  # per-axis standard deviation of a rotation increment (rotation vector)
    lateral_mm: float = 30.0  # the walk stays within +- this of the start in base x and y ...
    down_mm: float = 70.0  # ... this far below the start (enough to reach the fixture) ...
    up_mm: float = 10.0  # ... this far above ...
    tilt_deg: float = 10.0  # ... and this rotation from the start orientation
    duration_s: float = 10.0  # simulated time it walks before it is finished


class RandomWalkPolicy:
    """The chance floor: from the first observed ``ee_pose``, a random walk of the commanded
    pose (Gaussian increments, clipped into a box around the start), seeded from
    ``task_info.seed`` only, so an episode replays exactly. Acts on observations only."""

    observations = ("ee_pose",)
    privileged = False

    def __init__(self, config: RandomWalkConfig = RandomWalkConfig()):
        self.config = config
        self._rng = np.random.default_rng(0)
        self._start: np.ndarray | None = None

    def reset(self, task_info: TaskInfo) -> None:
        self._rng = np.random.default_rng(task_info.seed)
        self._start = None
        self._offset_p, self._offset_r = np.zeros(3), np.zeros(3)
        self._steps_left = int(round(self.config.duration_s * task_info.control_hz))

    def finished(self) -> bool:
        return self._steps_left <= 0

    def act(self, obs: dict) -> np.ndarray:
        cfg = self.config
        self._steps_left -= 1
        if self._start is None:
            self._start = se3.pose9_to_pose(obs["ee_pose"])
        self._offset_p = np.clip(self._offset_p + self._rng.normal(0.0, cfg.step_mm * 1e-3, 3),
                                 np.array([-cfg.lateral_mm, -cfg.lateral_mm, -cfg.down_mm]) * 1e-3,
                                 np.array([cfg.lateral_mm, cfg.lateral_mm, cfg.up_mm]) * 1e-3)
        r = self._offset_r + self._rng.normal(0.0, np.deg2rad(cfg.step_deg), 3)
        limit = np.deg2rad(cfg.tilt_deg)
        self._offset_r = r if np.linalg.norm(r) <= limit else r * (limit / np.linalg.norm(r))
        T = se3.make_pose(se3.exp_so3(self._offset_r) @ self._start[:3, :3], self._start[:3, 3] + self._offset_p)
        return se3.pose_to_pose9(T)


# Factories (the entry points): factory(checkpoint=None, **kwargs) -> policy. The reference
# policies have no checkpoint; kwargs go to the config.
def _no_checkpoint(name: str, checkpoint: str | None) -> None:
    if checkpoint is not None:
        raise ValueError(f"the {name} policy takes no checkpoint")


def scripted(checkpoint: str | None = None, **kwargs) -> ScriptedPolicy:
    _no_checkpoint("scripted", checkpoint)
    return ScriptedPolicy(ExpertConfig(**kwargs))


def pose_servo(checkpoint: str | None = None, **kwargs) -> PoseServoPolicy:
    _no_checkpoint("pose-servo", checkpoint)
    return PoseServoPolicy(ExpertConfig(**kwargs))


def blind_push(checkpoint: str | None = None, **kwargs) -> BlindPushPolicy:
    _no_checkpoint("blind-push", checkpoint)
    return BlindPushPolicy(**kwargs)


def random_walk(checkpoint: str | None = None, **kwargs) -> RandomWalkPolicy:
    _no_checkpoint("random", checkpoint)
    return RandomWalkPolicy(RandomWalkConfig(**kwargs))


# The two references that run the expert's logic, on the true state and on the observed
# poses: what the diagnosis scripts (benchmarks/jam_trace.py, invalid_forensics.py,
# solver_options.py) take by name.
EXPERT_REFERENCES = {"scripted": scripted, "pose-servo": pose_servo}

# Each reference policy's privilege by its factory's import path: a results file of one
# must say the same (the leaderboard checks it).
PRIVILEGED = {f"{__name__}:{factory.__name__}": cls.privileged
              for factory, cls in ((scripted, ScriptedPolicy), (pose_servo, PoseServoPolicy),
                                   (blind_push, BlindPushPolicy), (random_walk, RandomWalkPolicy))}
