"""Episode seeds: fixed public lists per split, and a salted mode for verification.

Every episode of an evaluation has two seeds: the environment's (``env.reset(seed=)``:
placement, grasp offset, perception noise) and the policy's (``TaskInfo.seed``, for the
policy's own random number generator). Episode ``i`` of split ``s`` gets

- **public** seeds: ``env_seed = PUBLIC_BASE[s] + i`` and ``policy_seed =
  derive("public", s, i, "policy")``. Anyone can reproduce them; results on them are
  comparable but an author could have tuned on them. The bases keep evaluation seeds away
  from the small seeds (0, 1, ...) that demonstrations and tests use.
- **salted** seeds: ``env_seed = derive(salt, s, i, "env")`` and ``policy_seed =
  derive(salt, s, i, "policy")`` with the salt from the environment variable
  ``INSERTBENCH_SEED_SALT``. A maintainer reruns a submission on seeds its author never
  saw; the results file records only the salt's SHA-256, never the salt.

``derive`` is the first 53 bits of SHA-256 over ``"insertbench-seed|{key}|{split}|{i}|{role}"``
(53 bits: exact in every JSON reader). The policy seed is never the env seed, so a policy
cannot replay the episode's draws from it.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass

SALT_ENV = "INSERTBENCH_SEED_SALT"
SEED_MODES = ("public", "salted")
PUBLIC_BASE = {"train": 3_000_000, "id": 1_000_000, "ood": 2_000_000}


def derive(key: str, split: str, index: int, role: str) -> int:
    """A 53-bit seed from a key (the salt, or "public"), the split, the episode index and
    the role ("env" or "policy")."""
    digest = hashlib.sha256(f"insertbench-seed|{key}|{split}|{index}|{role}".encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 11


@dataclass(frozen=True)
class EpisodeSeeds:
    env_seed: int
    policy_seed: int


def episode_seeds(split: str, index: int, salt: str | None = None) -> EpisodeSeeds:
    """The seeds of episode ``index`` of ``split``: public without a salt, salted with one."""
    if split not in PUBLIC_BASE:
        raise ValueError(f"unknown split {split!r}; expected one of {list(PUBLIC_BASE)}")
    if index < 0:
        raise ValueError(f"episode index must be >= 0, got {index}")
    if salt is None:
        return EpisodeSeeds(PUBLIC_BASE[split] + index, derive("public", split, index, "policy"))
    if not salt:
        raise ValueError("the seed salt must not be empty")
    return EpisodeSeeds(derive(salt, split, index, "env"), derive(salt, split, index, "policy"))


def salt_from_environment() -> str:
    """The salt of salted mode, from ``INSERTBENCH_SEED_SALT`` (ValueError if unset or empty)."""
    salt = os.environ.get(SALT_ENV, "")
    if not salt:
        raise ValueError(f"salted seeds need the salt in the environment variable {SALT_ENV}")
    return salt


def salt_digest(salt: str) -> str:
    """What a results file records of the salt: its SHA-256, so a maintainer holding the
    salt can check which one was used without the file revealing it."""
    return hashlib.sha256(salt.encode()).hexdigest()
