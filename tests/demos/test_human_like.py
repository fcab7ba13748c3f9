"""Human-like variability: seeded draws within their ranges, a misjudged entry that the
expert's search corrects, and the issue's variability targets over sets of demos."""

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import insertbench  # noqa: F401
from insertbench.demos import DemoConfig, HumanLikeConfig, HumanLikeExpert, generate_demos
from insertbench.demos.human_like import draw_style
from insertbench.demos.measures import approach_path_mm, variability
from insertbench.demos.record import record_episode
from insertbench.expert import ExpertConfig
from insertbench.tasks import metal_part

SPEC = metal_part(0.03)
START_MM = np.array([20.0, -10.0, 50.0])


def _style(seed, **overrides):
    return draw_style(HumanLikeConfig(**overrides), np.random.default_rng(seed), START_MM, SPEC)


def test_same_seed_same_style_other_seed_other_style():
    assert _style(3) == _style(3)
    assert _style(3) != _style(4)


def test_via_point_lies_off_the_straight_approach_within_range():
    cfg, hover = HumanLikeConfig(), np.array([0.0, 0.0, ExpertConfig().hover_mm])
    axis = (hover - START_MM) / np.linalg.norm(hover - START_MM)
    for seed in range(20):
        via = np.array(_style(seed).via_point_mm)
        rel = via - START_MM
        off_line = np.linalg.norm(rel - (rel @ axis) * axis)
        along = (rel @ axis) / np.linalg.norm(hover - START_MM)
        assert cfg.via_offset_mm[0] - 1e-9 <= off_line <= cfg.via_offset_mm[1] + 1e-9
        assert cfg.via_fraction[0] - 1e-9 <= along <= cfg.via_fraction[1] + 1e-9
        assert via[2] >= cfg.via_min_height_mm


def test_misjudged_aim_lands_beyond_the_chamfer():
    for seed in range(10):
        s = _style(seed, misjudge_probability=1.0)
        radius = np.hypot(*s.misjudge_mm)
        assert s.misjudged and radius > SPEC.chamfer_mm + SPEC.gap_mm
    assert not any(_style(seed, misjudge_probability=0.0).misjudged for seed in range(10))


def test_speeds_are_drawn_around_the_expert_s():
    base, cfg = ExpertConfig(), HumanLikeConfig()
    speeds = np.array([_style(seed).contact_speed_mm_s for seed in range(30)]) / base.contact_speed_mm_s
    assert speeds.min() >= cfg.contact_speed_factor[0] and speeds.max() <= cfg.contact_speed_factor[1]
    assert speeds.std() > 0.05


@pytest.mark.parametrize("bad", [dict(via_offset_mm=(5.0, 1.0)), dict(pause_s=(-1.0, 1.0)),
                                 dict(misjudge_probability=1.5), dict(tremor_mm=-0.1)])
def test_bad_config_raises(bad):
    with pytest.raises(ValueError):
        HumanLikeConfig(**bad)


def test_misjudged_entry_is_searched_out_and_inserted():
    env = gym.make("InsertBench/MetalPart-0.03mm-v1")
    base = env.unwrapped
    actor = HumanLikeExpert(base.control_hz, base.task_spec, seed=0, config=HumanLikeConfig(misjudge_probability=1.0))
    demo = record_episode(env, actor, seed=0, split="train", horizon=20)
    assert demo.success and demo.style["misjudged"]
    first_search = np.flatnonzero(demo.phase == "retract")[0]
    # It landed on the fixture's face beside the hole (held at the entry plane, off the axis) ...
    assert abs(demo.info["insertion_depth_mm"][first_search]) < 0.3
    assert demo.info["lateral_error_mm"][first_search] > SPEC.chamfer_mm
    # ... lifted off, re-aligned over the true hole, and went in.
    assert demo.has_search and "align" in demo.phase[first_search:]
    assert demo.info["lateral_error_mm"][-1] < SPEC.clearance_mm


def test_human_like_demos_vary_and_the_plain_expert_does_not(human_demos):
    human = variability(human_demos.demos)
    plain = variability(generate_demos(DemoConfig(human_demos.config.env_id, n=3, seed=0, human_like=None)).demos)
    assert human["approach_spread_mm"] >= 2.0 > plain["approach_spread_mm"]
    assert human["duration_cv"] >= 0.10 > plain["duration_cv"]
    # Each human-like approach bends towards its via point (the arm's lag cuts the corner).
    for d in human_demos.demos:
        path = approach_path_mm(d)
        axis = (path[-1] - path[0]) / np.linalg.norm(path[-1] - path[0])

        def off_chord(x):
            r = x - path[0]
            return r - (r @ axis) * axis

        via_off = off_chord(np.array(d.style["via_point_mm"]))
        direction = via_off / np.linalg.norm(via_off)
        assert max(off_chord(x) @ direction for x in path) >= 0.5 * np.linalg.norm(via_off)


@pytest.mark.slow
@pytest.mark.parametrize("env_id", ["InsertBench/MetalPart-0.03mm-v1", "InsertBench/MetalPart-0.01mm-v1"])
def test_ten_demos_meet_the_variability_targets(env_id):
    gen = generate_demos(DemoConfig(env_id, n=10, seed=0))
    v = variability(gen.demos)
    assert v["n"] == 10
    assert v["approach_spread_mm"] >= 2.0
    assert v["duration_cv"] >= 0.10
    assert v["n_with_search"] >= 1


def test_docs_table_is_the_config():
    from pathlib import Path

    from insertbench.demos.human_like import config_table_markdown

    text = (Path(__file__).resolve().parents[2] / "docs" / "demos.md").read_text()
    begin, end = "<!-- human-like-table:begin -->\n", "<!-- human-like-table:end -->"
    assert text[text.index(begin) + len(begin):text.index(end)] == config_table_markdown()


def test_stuck_in_the_bore_the_operator_mostly_searches_on_and_on_the_face_retracts():
    from insertbench.expert import ScriptedExpert

    config = HumanLikeConfig()
    kinds = []
    for seed in range(400):
        human = HumanLikeExpert(30.0, SPEC, seed, config)
        human.expert = ScriptedExpert(30.0)  # made at the first act in an episode
        kinds.append(human._choose_search(5.0))
        assert human._choose_search(-0.02).kind == "retract"  # on the fixture's face
    counts = {k: sum(s.kind == k for s in kinds) / len(kinds) for k in ("spiral", "tilt", "backoff")}
    assert counts["spiral"] == pytest.approx(config.spiral_probability, abs=0.07)
    assert counts["tilt"] == pytest.approx(config.tilt_probability, abs=0.07)
    assert counts["backoff"] == pytest.approx(1 - config.spiral_probability - config.tilt_probability, abs=0.07)
    for s in kinds:  # every draw within its range
        if s.kind == "spiral":
            assert config.spiral_radius_mm[0] <= s.size <= config.spiral_radius_mm[1]
            assert config.spiral_s[0] <= s.duration_s <= config.spiral_s[1]
        elif s.kind == "tilt":
            assert config.tilt_deg[0] <= s.size <= config.tilt_deg[1]
    again = HumanLikeExpert(30.0, SPEC, 7, config)
    again.expert = ScriptedExpert(30.0)
    assert again._choose_search(5.0) == kinds[7]  # seeded


def test_some_demos_search_in_the_bore_on_the_way_in_drawn_apart_from_the_rest():
    from insertbench.expert import ScriptedExpert

    config = HumanLikeConfig()
    plans = [HumanLikeExpert(30.0, SPEC, seed, config)._entry_search for seed in range(400)]
    drawn = [p for p in plans if p is not None]
    assert len(drawn) / len(plans) == pytest.approx(config.entry_search_probability, abs=0.07)
    kinds = [s.kind for _, s in drawn]
    assert kinds.count("spiral") / len(kinds) == pytest.approx(
        config.spiral_probability / (config.spiral_probability + config.tilt_probability), abs=0.08)
    lo, hi = config.entry_search_past_chamfer_mm
    assert all(SPEC.chamfer_mm + lo <= depth <= SPEC.chamfer_mm + hi for depth, _ in drawn)
    # Its own stream: the style and the searches on a stall draw as without it.
    with_it, without = HumanLikeExpert(30.0, SPEC, 3, config), HumanLikeExpert(
        30.0, SPEC, 3, dataclasses.replace(config, entry_search_probability=0.0))
    assert without._entry_search is None
    for human in (with_it, without):
        human.expert = ScriptedExpert(30.0)
    assert with_it._choose_search(5.0) == without._choose_search(5.0)
    assert draw_style(config, with_it.rng, START_MM, SPEC) == draw_style(config, without.rng, START_MM, SPEC)


def test_a_search_on_the_way_in_begins_at_its_depth_and_the_demo_still_seats():
    from insertbench.demos.generate import make_env
    from insertbench.expert import SEATED_MM

    task = "InsertBench/MetalPart-0.28mm-v1"
    env = make_env(DemoConfig(task))  # as demos are recorded: on past the success trigger
    base = env.unwrapped
    actor = HumanLikeExpert(base.control_hz, base.task_spec, seed=1,
                            config=HumanLikeConfig(entry_search_probability=1.0, misjudge_probability=0.0))
    demo = record_episode(env, actor, seed=1, split="train", horizon=20)
    start = demo.style["entry_search_depth_mm"]
    assert base.task_spec.chamfer_mm < start < base.task_spec.insertion_depth_mm
    searching = np.flatnonzero(np.isin(demo.phase, ("spiral", "tilt")))
    assert demo.has_in_bore_search and not demo.has_retreat and demo.n_searches == 1
    depth = demo.info["insertion_depth_mm"]
    first_past = np.flatnonzero(depth >= start)[0]
    assert searching[0] == first_past  # no stall waited for
    # Seated and still at the end, not just triggered.
    assert demo.success and demo.truncations[-1] and depth[-1] >= base.task_spec.insertion_depth_mm - SEATED_MM
