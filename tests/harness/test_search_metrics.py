"""The search measures: on synthetic trajectories with known answers (a straight push, a
spiral, a known aim error), through the episode record and the worker's shared memory, and
on a real episode of the scripted expert aimed off the hole by a known error."""

import dataclasses
import math
import multiprocessing

import gymnasium as gym
import numpy as np
import pytest

import insertbench  # noqa: F401
from insertbench import se3
from insertbench.expert import ExpertConfig, Percept, ScriptedExpert
from insertbench.harness.episode import EpisodeJob, Progress, record, run_episode
from insertbench.harness.reference import ScriptedPolicy
from insertbench.harness.results import schema
from insertbench.harness.search_metrics import (RECORD_FIELDS, SearchState, advance, fold, measures, quartiles,
                                                summarise)
from insertbench.harness.worker import N_SHARED, SharedWatch, WorkerConfig, progress_of

DT = 1 / 30


def _descent(aim_xy, z_from, z_to, n):
    """A straight vertical descent at the lateral position ``aim_xy`` (mm)."""
    z = np.linspace(z_from, z_to, n)
    return np.column_stack([np.full(n, aim_xy[0]), np.full(n, aim_xy[1]), z])


def _measure(tips, contact_from):
    """Measures of a trajectory (one tip per control step) whose part touches from step ``contact_from`` on."""
    times = DT * np.arange(1, len(tips) + 1)
    state = fold(times, tips, np.arange(len(tips)) >= contact_from)
    return measures(state, times[-1]), times


def test_a_straight_push_travels_its_depth_and_stays_on_its_line():
    # 4 mm of free descent to the entry plane, touching from there, then 5 mm into the bore.
    free, inside = _descent((0.1, -0.05), 4.0, 0.0, 41)[:-1], _descent((0.1, -0.05), 0.0, -5.0, 51)
    m, times = _measure(np.vstack([free, inside]), contact_from=len(free))
    assert m["search_path_mm"] == pytest.approx(5.0, abs=1e-9)  # the free descent does not count
    assert m["search_excursion_mm"] == pytest.approx(0.0, abs=1e-12)
    assert m["contact_offset_mm"] == pytest.approx(math.hypot(0.1, 0.05), abs=1e-12)
    assert m["contact_time_s"] == pytest.approx(times[len(free)])
    assert m["contact_to_end_s"] == pytest.approx(50 * DT)


def test_a_spiral_reaches_its_radius_and_its_path_is_its_arc_length():
    r, turns, n = 0.8, 3, 3000  # an Archimedean spiral about the contact point (2.0, 1.0)
    theta = np.linspace(0.0, 2 * np.pi * turns, n)
    rho = r * theta / theta[-1]
    tips = np.column_stack([2.0 + rho * np.cos(theta), 1.0 + rho * np.sin(theta), np.full(n, -0.3)])
    m, _ = _measure(tips, contact_from=0)
    assert m["search_excursion_mm"] == pytest.approx(r, abs=1e-9)
    assert m["contact_offset_mm"] == pytest.approx(math.hypot(2.0, 1.0))
    a = r / theta[-1]  # rho = a theta: arc length a/2 (t sqrt(1 + t^2) + asinh t) at t = theta_end
    arc = a / 2 * (theta[-1] * math.sqrt(1 + theta[-1] ** 2) + math.asinh(theta[-1]))
    assert m["search_path_mm"] == pytest.approx(arc, rel=1e-3)


def test_the_excursion_is_lateral_only_and_measured_from_the_first_contact():
    # Touch at (1, 0), slide 0.4 mm across, come back and go 2 mm deeper.
    tips = [(1.0, 0.0, 0.0), (1.0, 0.4, 0.0), (1.0, 0.0, 0.0), (1.0, 0.0, -2.0)]
    m, _ = _measure(tips, contact_from=0)
    assert m["search_excursion_mm"] == pytest.approx(0.4)
    assert m["search_path_mm"] == pytest.approx(2.8)


def test_the_offset_at_first_contact_is_the_aim_error():
    aim = (0.6, -0.45)  # a descent aimed off the axis lands 0.75 mm from it
    tips = np.vstack([_descent(aim, 3.0, 0.0, 31), _descent((0.0, 0.0), -0.5, -5.0, 10)])
    m, _ = _measure(tips, contact_from=30)  # touches at the end of the descent, then is moved
    assert m["contact_offset_mm"] == pytest.approx(0.75, abs=1e-12)


def test_a_part_that_never_touches_has_no_measures():
    state = fold(DT * np.arange(5), _descent((1.0, 1.0), 5.0, 4.0, 5), [False] * 5)
    assert not state.touched and measures(state, 10.0) == dict.fromkeys(RECORD_FIELDS)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="finite"):
        advance(SearchState(), 0.1, (0.0, np.nan, 0.0), True)
    with pytest.raises(ValueError, match="finite"):
        advance(SearchState(), 0.1, (0.0, 0.0), True)
    with pytest.raises(ValueError, match="before its first contact"):
        measures(advance(SearchState(), 2.0, (0.0, 0.0, 0.0), True), 1.0)
    with pytest.raises(ValueError, match="n times"):
        fold([0.0, 1.0], np.zeros((3, 3)), [True] * 3)


def test_cells_summarise_the_touched_episodes_and_count_old_records_as_unmeasured():
    def episode(offset, split="id"):
        touched = {"contact_time_s": 1.0, "contact_offset_mm": offset, "search_path_mm": 2 * (offset or 0),
                   "search_excursion_mm": 0.0, "contact_to_end_s": 3.0}
        measured = dict.fromkeys(RECORD_FIELDS) if offset is None else touched
        return {"env_id": "InsertBench/T", "split": split, **measured}

    old = {"env_id": "InsertBench/T", "split": "id"}  # a file written before the measures
    rows = summarise([episode(o) for o in (1.0, 2.0, 3.0, 4.0, 5.0, None)] + [old, episode(7.0, "ood")])
    cell, ood = rows
    assert (cell["split"], cell["episodes"], cell["recorded"], cell["touched"]) == ("id", 7, 6, 5)
    assert cell["contact_offset_mm"] == {"n": 5, "median": 3.0, "q1": 2.0, "q3": 4.0}
    assert cell["search_path_mm"]["median"] == 6.0
    assert ood["contact_offset_mm"]["median"] == 7.0 and ood["episodes"] == 1
    assert quartiles([None]) == {"n": 0, "median": None, "q1": None, "q3": None}


def _touched_progress():
    p = Progress()
    p.search = fold([0.1, 0.2], [(0.3, 0.4, 0.0), (0.3, 0.4, -1.0)], [True, True])
    return p


def test_the_record_carries_the_measures_and_the_schema_allows_them():
    job = EpisodeJob("InsertBench/MetalPart-0.28mm-v1", "id", index=0, seed=1, policy_seed=2)
    rec = record(job, _touched_progress(), success=True, failure_class=None, failure_message=None, success_time_s=1.1,
                 wall_s=0.0, policy_s=0.0)
    assert rec["contact_offset_mm"] == pytest.approx(0.5) and rec["search_path_mm"] == pytest.approx(1.0)
    assert rec["contact_to_end_s"] == pytest.approx(1.0)  # to the success
    episode = schema()["$defs"]["episode"]
    assert set(RECORD_FIELDS) <= set(episode["properties"]) and not set(RECORD_FIELDS) & set(episode["required"])


def test_the_measures_survive_the_ray_status_and_the_worker_s_shared_memory():
    p = _touched_progress()
    assert Progress.from_dict(dataclasses.asdict(p)) == p
    shared = multiprocessing.RawArray("d", N_SHARED)
    watch = SharedWatch(shared, WorkerConfig("m:f"))
    assert not progress_of(shared).search.touched  # a fresh worker's zeros are not a contact at 0 s
    watch.progress(p)
    assert progress_of(shared).search == p.search


class _AimedExpert(ScriptedExpert):
    """The scripted expert told the target is ``aim_mm`` (target frame) from where it is."""

    def __init__(self, control_hz, config, aim_mm):
        super().__init__(control_hz, config)
        self._A = se3.make_pose(np.eye(3), np.asarray(aim_mm) * 1e-3)

    def act(self, info):
        truth = Percept.from_info(info)
        return self.act_on(dataclasses.replace(truth, T_base_target=truth.T_base_target @ self._A))


class _AimedPolicy(ScriptedPolicy):
    def __init__(self, aim_mm):
        # Hovering until aligned (not the 1 s default) lets the servo settle onto the aim.
        super().__init__(ExpertConfig(align_timeout_s=5.0))
        self.aim_mm = aim_mm

    def reset(self, task_info):
        self._expert = _AimedExpert(task_info.control_hz, self.config, self.aim_mm)


def test_a_real_episode_records_its_aim_error_as_the_offset_at_first_contact():
    """The expert aimed 2 mm off along the target's x lands on the fixture's face beside the
    chamfer, 2 mm from the axis, give or take its lateral tracking error at the end of the
    descent (0.05 mm on this seed, up to 0.13 mm on others): tolerance 0.1 mm."""
    env_id = "InsertBench/MetalPart-0.28mm-v1"
    env = gym.make(env_id, disable_env_checker=True)
    job = EpisodeJob(env_id, "id", index=0, seed=1_000_000, policy_seed=1)
    rec = run_episode(env, _AimedPolicy((2.0, 0.0, 0.0)), job, (), privileged=True, max_steps=125)
    env.close()
    spec = env.unwrapped.task_spec
    assert rec["contact_offset_mm"] == pytest.approx(2.0, abs=0.1)
    assert rec["contact_offset_mm"] > spec.hole_x_mm / 2 - spec.part_x_mm / 2 + spec.chamfer_mm  # beyond the chamfer
    assert 0 < rec["contact_time_s"] < rec["sim_time_s"]
    assert rec["contact_to_end_s"] == pytest.approx(rec["sim_time_s"] - rec["contact_time_s"])
