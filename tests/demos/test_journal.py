"""A killed demonstration generation resumes from its journal: the finished attempts are
not recorded again, and the demonstrations equal an uninterrupted generation's."""

import numpy as np
import pytest

from insertbench.cli import main
from insertbench.demos import DemoConfig, generate, generate_demos
from insertbench.demos.journal import AttemptJournal

from .conftest import TASK


def test_a_killed_generation_resumes_with_the_same_demonstrations(tmp_path, monkeypatch, human_demos):
    config = DemoConfig(TASK, n=2, seed=0)  # human_demos: the same settings, n=4
    real, recorded = generate.record_episode, []

    def killed_after_one(env, actor, seed, *args):
        if recorded:
            raise KeyboardInterrupt  # the kill, during the second attempt
        recorded.append(seed)
        return real(env, actor, seed, *args)

    monkeypatch.setattr(generate, "record_episode", killed_after_one)
    with pytest.raises(KeyboardInterrupt):
        generate_demos(config, journal=AttemptJournal(tmp_path / "journal", config))

    def counted(env, actor, seed, *args):
        recorded.append(seed)
        return real(env, actor, seed, *args)

    monkeypatch.setattr(generate, "record_episode", counted)
    resumed = generate_demos(config, journal=AttemptJournal(tmp_path / "journal", config))
    assert recorded.count(0) == 1  # attempt 0 came from the journal, not from a second recording
    assert [a.seed for a in resumed.attempts] == [a.seed for a in human_demos.attempts[:len(resumed.attempts)]]
    for got, want in zip(resumed.demos, human_demos.demos[:2], strict=True):
        assert got.seed == want.seed and np.array_equal(got.actions, want.actions)
        assert np.array_equal(got.observations["rel_pose"], want.observations["rel_pose"])


def test_a_journal_refuses_other_settings(tmp_path):
    AttemptJournal(tmp_path / "j", DemoConfig(TASK, n=2, seed=0))
    with pytest.raises(ValueError, match="other settings.*seed"):
        AttemptJournal(tmp_path / "j", DemoConfig(TASK, n=2, seed=5))


def test_demos_resume_keeps_a_finished_dataset_and_refuses_other_settings(saved, monkeypatch, capsys):
    monkeypatch.setattr(generate, "generate_demos", lambda *a, **k: pytest.fail("a finished dataset was redone"))
    assert main(["demos", "--task", TASK, "--n", "4", "--resume", "--quiet"]) == 0
    assert "exists with these settings: kept" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="exists with other generator settings"):
        main(["demos", "--task", TASK, "--n", "4", "--seed", "9", "--resume", "--quiet"])
