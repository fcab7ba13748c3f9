"""Generate demonstrations of one task: seeded attempts of the human-like expert, failed
attempts dropped (by default) and counted.

Attempt k uses seed ``config.seed + k`` for the env's draws (placement, grasp, perception
noise) and the demonstrator's; attempts go on until ``n`` succeed or ``max_attempts`` have
been made.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import gymnasium as gym
from tqdm import tqdm

import insertbench  # noqa: F401  (registers the ids)
from insertbench.demos.demo import DEFAULT_HORIZON, Demo
from insertbench.demos.human_like import HumanLikeConfig, HumanLikeExpert
from insertbench.demos.record import record_episode
from insertbench.env import OBS_MODES
from insertbench.expert import ExpertConfig, ScriptedExpert
from insertbench.perception.noise import PROFILES
from insertbench.tasks import SPLITS, registered_ids

DEFAULT_N = 10  # the paper's demonstrations per task
DEFAULT_CROP_SIZE = 96  # the env's default crop side (px)


@dataclass(frozen=True)
class DemoConfig:
    """What to generate. ``pose_noise=None`` keeps the id's registered profile
    (``foundationpose``); ``human_like=None`` records the plain scripted expert."""

    env_id: str
    n: int = DEFAULT_N
    seed: int = 0
    split: str = "train"  # the paper's protocol: target fixed
    obs_mode: str = "pose"
    crop_size: int = DEFAULT_CROP_SIZE  # of the RGBD crops (image modes; an image policy's input size)
    pose_noise: str | None = None
    horizon: int = DEFAULT_HORIZON
    human_like: HumanLikeConfig | None = HumanLikeConfig()
    expert: ExpertConfig = ExpertConfig()
    keep_failed: bool = False
    max_attempts: int | None = None  # default 3 n
    seat: bool = True  # record past the success trigger until the part is seated and still (demos.record)

    def __post_init__(self):
        if self.env_id not in registered_ids():
            raise ValueError(f"unknown env id {self.env_id!r}; known: {', '.join(registered_ids())}")
        if self.n < 1:
            raise ValueError(f"n must be >= 1, got {self.n}")
        if self.split not in SPLITS:
            raise ValueError(f"split must be one of {SPLITS}, got {self.split!r}")
        if self.obs_mode not in OBS_MODES:
            raise ValueError(f"obs_mode must be one of {OBS_MODES}, got {self.obs_mode!r}")
        if isinstance(self.crop_size, bool) or not isinstance(self.crop_size, int) or self.crop_size < 8:
            raise ValueError(f"crop_size must be a whole number of pixels >= 8, got {self.crop_size!r}")
        if self.pose_noise is not None and self.pose_noise not in PROFILES:
            # A name, not a NoiseProfile object: the dataset's env spec must be JSON.
            raise ValueError(f"pose_noise must be a profile name ({', '.join(PROFILES)}) or None")
        if self.horizon < 1:
            raise ValueError(f"horizon must be >= 1, got {self.horizon}")
        if self.max_attempts is not None and self.max_attempts < 1:
            raise ValueError("max_attempts must be >= 1")

    @property
    def attempts_limit(self) -> int:
        return self.max_attempts if self.max_attempts is not None else 3 * self.n

    @property
    def noise_profile(self) -> str:
        return self.pose_noise if self.pose_noise is not None else gym.spec(self.env_id).kwargs["pose_noise"]

    def to_dict(self) -> dict:
        return dataclasses.asdict(self) | {"pose_noise": self.noise_profile}


@dataclass
class Attempt:
    seed: int
    success: bool
    failure_class: str | None
    n_steps: int
    n_searches: int
    wall_s: float  # not stored in datasets (they must not depend on the machine's speed)


@dataclass
class Generated:
    config: DemoConfig
    demos: list[Demo]  # what goes into the dataset (successful attempts unless keep_failed)
    attempts: list[Attempt] = field(default_factory=list)

    @property
    def n_failed(self) -> int:
        return sum(not a.success for a in self.attempts)


def make_env(config: DemoConfig, **kwargs) -> gym.Env:
    """The env demos of ``config`` are recorded in (its spec is what a dataset stores)."""
    return gym.make(config.env_id, split=config.split, obs_mode=config.obs_mode, pose_noise=config.noise_profile,
                    crop_size=config.crop_size, terminate_on_success=not config.seat, **kwargs)


def make_actor(config: DemoConfig, env: gym.Env, seed: int):
    base = env.unwrapped
    if config.human_like is None:
        return ScriptedExpert(base.control_hz, config.expert)
    return HumanLikeExpert(base.control_hz, base.task_spec, seed, config.human_like, config.expert)


def generate_demos(config: DemoConfig, env: gym.Env | None = None, progress: bool = False,
                   journal=None) -> Generated:
    """Record attempts until ``config.n`` succeed (or ``attempts_limit`` is reached).
    ``env`` overrides the env made from the config (tests use a shorter time limit).
    ``journal`` (insertbench.demos.journal.AttemptJournal): attempts it holds are taken from
    it instead of recorded again, and each new one is added to it."""
    env = env if env is not None else make_env(config)
    out = Generated(config=config, demos=[])
    n_ok = 0
    done = journal.load() if journal is not None else {}
    bar = tqdm(total=config.n, desc=config.env_id.removeprefix("InsertBench/"), unit="demo", disable=not progress)
    for k in range(config.attempts_limit):
        if n_ok == config.n:
            break
        seed = config.seed + k
        if k in done:
            attempt, demo = done[k]
        else:
            t0 = time.perf_counter()
            demo = record_episode(env, make_actor(config, env, seed), seed, config.split, config.horizon)
            attempt = Attempt(seed, demo.success, demo.failure_class, demo.n_steps, demo.n_searches,
                              time.perf_counter() - t0)
            if journal is not None:
                journal.append(k, attempt, demo if demo.success or config.keep_failed else None)
        out.attempts.append(attempt)
        if demo is not None and demo.success:
            n_ok += 1
            bar.update(1)
        if demo is not None and (demo.success or config.keep_failed):
            out.demos.append(demo)
        bar.set_postfix(failed=out.n_failed)
    bar.close()
    return out
