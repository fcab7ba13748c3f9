"""Results files: the asset hash sees the mating geometry, the log survives a cut line, the
final document is canonical and schema-checked."""

import copy
import json
import random

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import insertbench  # noqa: F401
from insertbench.harness import results


def _model(env_id="InsertBench/MetalPart-0.28mm-v1"):
    return copy.deepcopy(gym.make(env_id, disable_env_checker=True).unwrapped.model)


def test_asset_hash_changes_with_the_part_or_fixture_geometry_only():
    m = _model()
    h = results.asset_hash(m)
    assert h == results.asset_hash(_model()) and len(h) == 16
    assert h != results.asset_hash(_model("InsertBench/MetalPart-0.08mm-v1"))  # a 0.1 mm wider hole
    for body in ("source", "target_bore"):
        changed = _model()
        g = np.flatnonzero(changed.geom_bodyid == changed.body(body).id)[0]
        changed.geom_size[g, 0] += 1e-6  # a micrometre
        assert results.asset_hash(changed) != h, body
    moved = _model()
    moved.body_pos[moved.body("target_top").id, 2] += 1e-6  # a fixture piece moved in the fixture
    assert results.asset_hash(moved) != h
    robot = _model()
    g = np.flatnonzero(robot.geom_bodyid == robot.body("base_link").id)[0]
    robot.geom_size[g] *= 2  # the robot is not the task's geometry
    assert results.asset_hash(robot) == h


def test_the_log_drops_a_line_cut_by_a_kill_and_continues_cleanly(tmp_path):
    path = tmp_path / "r.json.episodes.jsonl"
    log = results.EpisodeLog(path, {"schema_version": results.SCHEMA_VERSION, "x": 1})
    log.append({"index": 0})
    log.close()
    with open(path, "a") as f:
        f.write('{"index": 1, "succ')  # killed mid-write, or a line a running run is writing
    size = path.stat().st_size
    assert results.read_log(path, repair=False)[1] == [{"index": 0}] and path.stat().st_size == size
    header, episodes = results.read_log(path)
    assert header["x"] == 1 and episodes == [{"index": 0}]
    log = results.EpisodeLog(path, None)
    log.append({"index": 1})
    log.close()
    assert results.read_log(path)[1] == [{"index": 0}, {"index": 1}]
    with pytest.raises(FileExistsError):  # a new run never overwrites a log
        results.EpisodeLog(path, {"schema_version": results.SCHEMA_VERSION})


def _episode(task, split, index, success=True):
    return {"env_id": task, "split": split, "index": index, "seed": 1, "policy_seed": 2, "success": success,
            "failure_class": None if success else "jam", "failure_message": None, "steps": 10, "sim_time_s": 1.0,
            "success_time_s": 1.0 if success else None, "final_depth_mm": 14.0, "lateral_error_mm": 0.01,
            "max_penetration_um": 0.5, "max_wall_penetration_um": 0.2, "grasp_slip_mm": 0.01, "grasp_slip_deg": 0.02,
            "physics_valid": True, "n_projected": 0, "wall_s": 0.1, "policy_s": 0.01}


def _header(tasks, splits):
    policy = {"id": "p", "target": "m:f", "source": "import path", "privileged": False, "observations": [],
              "obs_mode": "pose", "checkpoint": None, "checkpoint_sha256": None, "kwargs": {}}
    settings = {"tasks": tasks, "splits": splits, "episodes": 2, "workers": 1, "step_timeout_s": 30.0,
                "max_steps": None}
    fp = {t: {"spec_hash": "0" * 16, "asset_hash": "1" * 16, "physics_hash": "2" * 16, "clearance_mm": 0.1,
              "pose_noise": "none", "pose_noise_scale": 1.0, "control_hz": 30.0} for t in tasks}
    return results.build_header(policy=policy, seeds={"mode": "public", "salt_sha256": None}, settings=settings,
                                tasks=fp)


def test_final_document_is_in_canonical_order_whatever_the_completion_order(tmp_path):
    tasks, splits = ["T/B-v0", "T/A-v0"], ["ood", "id"]
    eps = [_episode(t, s, i, success=i == 0) for t in tasks for s in splits for i in range(2)]
    shuffled = eps[:]
    random.Random(0).shuffle(shuffled)
    doc = results.finalise(_header(tasks, splits), shuffled)
    assert doc["episodes"] == eps  # tasks, then splits as the settings list them, then index
    assert [(r["env_id"], r["split"], r["successes"]) for r in doc["summary"]] == \
        [(t, s, 1) for t in tasks for s in splits]
    out = tmp_path / "r.json"
    results.write_json_atomic(out, doc)
    assert json.loads(out.read_text()) == doc and list(tmp_path.iterdir()) == [out]


@pytest.mark.parametrize("edit,where", [
    (lambda d: d.pop("tasks"), "top level"),
    (lambda d: d["episodes"][0].update(failure_class="crashed"), "episodes/0"),
    (lambda d: d["episodes"][1].update(success=True), "episodes/1"),  # success with a failure class
    (lambda d: d["seeds"].update(mode="secret"), "seeds/mode"),
])
def test_schema_violations_say_where(edit, where):
    episodes = [_episode("T/A-v0", "id", 0), _episode("T/A-v0", "id", 1, success=False)]
    doc = results.finalise(_header(["T/A-v0"], ["id"]), episodes)
    edit(doc)
    with pytest.raises(results.ResultsInvalid, match=where):
        results.validate(doc)


def test_physics_hash_changes_with_the_compliance_timestep_and_contact_settings_only():
    from insertbench.env import InsertionEnv

    def hash_of(**kwargs):
        env = InsertionEnv("MetalPart", 0.08, pose_noise="none", **kwargs)
        return results.physics_hash(env.model, env.physics)

    base = hash_of()
    assert base == hash_of() and len(base) == 16  # a rebuilt model hashes the same
    assert base == hash_of(pose_noise_scale=0.5, split="id")  # neither is physics
    others = {hash_of(compliance="rcc"), hash_of(compliance="stiff"), hash_of(max_timestep_s=0.1e-3)}
    assert base not in others and len(others) == 3


def test_physics_hash_changes_with_a_collision_flag():
    """A disabled collision feature (Plug's multi-contact) is physics: it shows in the hash."""
    from insertbench.env import InsertionEnv

    env = InsertionEnv("MetalPart", 0.08, pose_noise="none")
    base = results.physics_hash(env.model, env.physics)
    env.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_MULTICCD)
    assert results.physics_hash(env.model, env.physics) != base
