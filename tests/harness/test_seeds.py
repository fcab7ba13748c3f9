"""Public seed lists follow their documented rule; salted seeds depend on the salt only."""

import pytest

from insertbench.harness.seeds import (PUBLIC_BASE, SALT_ENV, derive, episode_seeds, salt_digest,
                                       salt_from_environment)


def test_public_seeds_follow_the_documented_rule():
    assert episode_seeds("id", 0).env_seed == 1_000_000
    assert episode_seeds("ood", 99).env_seed == 2_000_099
    assert episode_seeds("id", 7).policy_seed == derive("public", "id", 7, "policy")
    # Evaluation seeds never coincide with the small seeds demonstrations use, nor across splits.
    ids = {episode_seeds(s, i).env_seed for s in PUBLIC_BASE for i in range(1000)}
    assert len(ids) == 3000 and min(ids) >= 1_000_000


def test_the_policy_seed_is_not_the_env_seed():
    for split in ("id", "ood"):
        for i in range(50):
            s = episode_seeds(split, i)
            assert s.policy_seed != s.env_seed and 0 <= s.policy_seed < 2**53


def test_salted_seeds_depend_on_the_salt_and_differ_from_the_public_ones():
    a, b = episode_seeds("id", 3, salt="alpha"), episode_seeds("id", 3, salt="beta")
    assert a == episode_seeds("id", 3, salt="alpha")
    assert a != b and a.env_seed != episode_seeds("id", 3).env_seed
    assert a.env_seed < 2**53 and a.env_seed != a.policy_seed


def test_salt_comes_from_the_environment_and_is_recorded_only_as_a_digest(monkeypatch):
    monkeypatch.delenv(SALT_ENV, raising=False)
    with pytest.raises(ValueError, match=SALT_ENV):
        salt_from_environment()
    monkeypatch.setenv(SALT_ENV, "s3cret")
    assert salt_from_environment() == "s3cret"
    assert "s3cret" not in salt_digest("s3cret") and len(salt_digest("s3cret")) == 64


@pytest.mark.parametrize("args", [("test", 0), ("id", -1)])
def test_bad_split_or_index_is_refused(args):
    with pytest.raises(ValueError):
        episode_seeds(*args)
