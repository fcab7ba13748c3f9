"""Minari datasets: the id rule, a bit-exact round trip, the recovered env, failures counted."""

import dataclasses

import gymnasium as gym
import minari
import numpy as np
import pytest
from minari.dataset.minari_dataset import parse_dataset_id

from insertbench.demos import DemoConfig, dataset_id, generate_demos, load_demos, load_metadata, save_dataset
from insertbench.demos.demo import RECORDED_PHASES
from insertbench.demos.dataset import dataset_file
from insertbench.env import InsertionEnv
from insertbench.demos.replay import replay
from insertbench.tasks import registered_ids


def test_dataset_id_rule():
    assert dataset_id("InsertBench/USBC-v1", obs_mode="pose") == "insertbench/usbc/scripted-v1"
    assert dataset_id("InsertBench/MetalPart-0.01mm-v1") == "insertbench/metalpart-0p01mm/scripted-v1"
    assert dataset_id("InsertBench/Plug-v1", "pose+rgbd") == "insertbench/plug/scripted-rgbd-v1"
    assert dataset_id("InsertBench/Plug-v1", "pose", pose_noise="foundationpose") == "insertbench/plug/scripted-v1"
    assert (dataset_id("InsertBench/USBC-v1", "all", pose_noise="heavy", split="id", n=50)
            == "insertbench/usbc/scripted-all-noise-heavy-id-n50-v1")
    assert dataset_id("InsertBench/USBC-v1", "pose+rgbd", crop_size=320) == "insertbench/usbc/scripted-rgbd-crop320-v1"
    assert dataset_id("InsertBench/USBC-v1", "pose", crop_size=320) == "insertbench/usbc/scripted-v1"  # no crops
    parse_dataset_id(dataset_id("InsertBench/USBC-v1", "pose+rgbd", crop_size=320))
    ids = {dataset_id(e, m) for e in registered_ids() for m in ("pose", "pose+rgbd", "pose+pointcloud", "all")}
    assert len(ids) == 24  # distinct for every task and obs mode
    for i in ids:
        parse_dataset_id(i)  # Minari accepts every one


@pytest.mark.parametrize("args", [("InsertBench/MetalPart-v1",), ("USBC-v1",), ("InsertBench/USBC-v1", "rgbd")])
def test_dataset_id_rejects_what_it_cannot_name(args):
    with pytest.raises(ValueError):
        dataset_id(*args)


def test_round_trip_through_minari_is_bit_exact(saved, human_demos):
    ds = minari.load_dataset(saved)
    assert ds.total_episodes == 4 and ds.total_steps == sum(d.n_steps for d in human_demos.demos)
    for ep, d in zip(ds.iterate_episodes(), human_demos.demos):
        assert set(ep.observations) == set(d.observations)
        for k in d.observations:
            assert np.array_equal(ep.observations[k], d.observations[k]), k
        assert np.array_equal(ep.actions, d.actions)
        assert np.array_equal(ep.rewards, d.rewards) and np.array_equal(ep.terminations, d.terminations)
        assert np.array_equal(ep.infos["labels"][:-1], d.labels)
        assert np.array_equal(ep.infos["true"]["rel_pose"], d.rel_pose_true)
        assert [RECORDED_PHASES[c] for c in ep.infos["phase"][:-1]] == list(d.phase)


def test_load_demos_returns_what_was_recorded(saved, human_demos):
    loaded = load_demos(saved)
    assert [d.seed for d in loaded] == [0, 1, 2, 3]
    for a, b in zip(loaded, human_demos.demos):
        for f in dataclasses.fields(b):
            va, vb = getattr(a, f.name), getattr(b, f.name)
            if isinstance(vb, dict) and vb and isinstance(next(iter(vb.values())), np.ndarray):
                assert va.keys() == vb.keys() and all(np.array_equal(va[k], vb[k]) for k in vb), f.name
            elif isinstance(vb, np.ndarray):
                assert np.array_equal(va, vb) and va.dtype == vb.dtype, f.name
            else:
                assert va == vb, f.name
    # By folder and by file too.
    path = dataset_file(saved)
    assert np.array_equal(load_demos(path.parent.parent)[2].actions, loaded[2].actions)
    assert np.array_equal(load_demos(path)[1].labels, loaded[1].labels)


def test_metadata_counts_the_attempts(saved):
    meta = load_metadata(saved)
    assert meta["n_attempts"] == 4 and meta["n_failed"] == 0 and meta["control_hz"] == 30.0
    assert meta["generator"]["pose_noise"] == "foundationpose" and meta["generator"]["horizon"] == 20
    assert meta["phases"] == list(RECORDED_PHASES)


def test_recovered_env_is_configured_as_recorded_and_replays_the_demo(saved, human_demos):
    ds = minari.load_dataset(saved)
    env = ds.recover_environment()
    base = env.unwrapped
    assert env.spec.id == "InsertBench/MetalPart-0.28mm-v1"
    assert (base.noise_profile.name, base.obs_mode, base.split, base.task_spec.clearance_mm) == (
        "foundationpose", "pose", "train", 0.28)
    assert ds.recover_environment(eval_env=True).unwrapped.split == "id"
    replay(ds, human_demos.demos[0])  # raises ReplayMismatch unless every observation is reproduced


def test_failed_attempts_are_dropped_and_counted(minari_root):
    cfg = DemoConfig("InsertBench/MetalPart-0.28mm-v1", n=1, max_attempts=2, horizon=3)
    short = dataclasses.replace(gym.make(cfg.env_id).unwrapped.task_spec, time_limit_s=0.3)  # nobody inserts in 0.3 s
    env = InsertionEnv(task_spec=short)  # the bare class: a registered id refuses another task_spec
    dropped = generate_demos(cfg, env=env)
    assert dropped.demos == [] and dropped.n_failed == 2 and [a.seed for a in dropped.attempts] == [0, 1]
    classes = [a.failure_class for a in dropped.attempts]
    assert set(classes) <= {"timeout", "miss"}  # still above (or beside) the hole
    with pytest.raises(ValueError, match="all failed"):
        save_dataset(dropped)
    kept = generate_demos(dataclasses.replace(cfg, keep_failed=True), env=env)
    ds = save_dataset(kept, "insertbench/test/kept-failures-v0")
    meta = load_metadata(ds.id)
    assert meta["n_failed"] == 2 and sum(meta["failure_classes"].values()) == 2
    assert [(d.success, d.failure_class) for d in load_demos(ds.id)] == [(False, c) for c in classes]


def test_an_existing_dataset_is_only_replaced_when_asked(saved, human_demos):
    with pytest.raises(FileExistsError):
        save_dataset(human_demos)
    other = save_dataset(human_demos, "insertbench/test/replaced-v0")
    again = save_dataset(human_demos, other.id, overwrite=True, compression="none")
    assert again.total_episodes == 4 and load_metadata(other.id)["compression"] == "none"


def test_unknown_dataset_says_how_to_make_it(minari_root):
    with pytest.raises(FileNotFoundError, match="insertbench demos"):
        load_demos("insertbench/usbc/nothing-v0")
    with pytest.raises(FileNotFoundError):
        load_demos("not an id or path")


def test_image_dataset_round_trip_and_compression(minari_root, needs_gl):
    cfg = DemoConfig("InsertBench/MetalPart-0.28mm-v1", n=1, max_attempts=1, obs_mode="pose+rgbd", keep_failed=True)
    short = dataclasses.replace(gym.make(cfg.env_id).unwrapped.task_spec, time_limit_s=0.5)
    gen = generate_demos(cfg, env=InsertionEnv(obs_mode=cfg.obs_mode, task_spec=short))
    (d,) = gen.demos
    assert d.observations["rgb"].shape == (16, 96, 96, 3) and d.observations["rgb"].dtype == np.uint8
    assert d.observations["depth"].dtype == np.float32
    sizes = {}
    for compression in ("none", "gzip"):
        ds = save_dataset(gen, f"insertbench/test/rgbd-{compression}-v0", compression=compression)
        sizes[compression] = dataset_file(ds.id).stat().st_size
        ep = next(ds.iterate_episodes())
        for k in ("rgb", "depth", "goal_rgb", "goal_depth", "crop_box", "rel_pose"):
            assert np.array_equal(ep.observations[k], d.observations[k]), k  # lossless: no JPEG
            assert np.array_equal(load_demos(ds.id)[0].observations[k], d.observations[k]), k
    assert sizes["gzip"] < 0.5 * sizes["none"]  # the goal crops repeat every step


def test_resume_looks_for_the_dataset_of_its_own_crop_size(saved, minari_root):
    """``saved_with`` (the demos' --resume) checks the id the config saves under, crop size
    included: a finished dataset of the default crops is not taken for a 320 px config's."""
    import shutil

    from insertbench.demos.dataset import config_dataset_id, saved_with

    task = "InsertBench/MetalPart-0.28mm-v1"  # the task of ``saved`` (conftest)
    crops320 = DemoConfig(task, n=4, seed=0, obs_mode="pose+rgbd", crop_size=320)
    default_crops = dataclasses.replace(crops320, crop_size=DemoConfig(task).crop_size)
    assert config_dataset_id(crops320) != config_dataset_id(default_crops)
    shutil.copytree(minari.storage.get_dataset_path(saved), minari.storage.get_dataset_path(config_dataset_id(default_crops)))
    assert saved_with(crops320) is False  # its own dataset does not exist yet
    with pytest.raises(ValueError, match="other generator settings"):
        saved_with(default_crops)  # the copy holds the pose-only generator's settings
