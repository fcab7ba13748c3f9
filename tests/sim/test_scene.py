"""The scene loads the shipped assets: visual meshes that never collide, CoACD hulls of the
bulk that do (massless, with the mating contact parameters), the exact pieces hidden."""

import mujoco
import numpy as np
import pytest

from insertbench.geometry import fixture_pieces, part_mass_kg, part_pieces
from insertbench.geometry.assets import COLLISION_GROUP, VISUAL_GROUP, find_assets
from insertbench.geometry.pieces import Cylinder
from insertbench.sim.physics import PhysicsSettings
from insertbench.sim.scene import SceneIds, build_model
from insertbench.tasks import make_spec, plug, registered_ids

MESH = mujoco.mjtGeom.mjGEOM_MESH


def _model(spec):
    physics = PhysicsSettings.for_task(spec)
    return build_model(spec, physics), physics


@pytest.mark.parametrize("env_id", list(registered_ids()))
def test_registered_tasks_load_their_visuals_and_hulls(env_id):
    spec = make_spec(**registered_ids()[env_id])
    assets = find_assets(spec)
    m, physics = _model(spec)
    ids = SceneIds.of(m)
    names = [m.geom(g).name for g in range(m.ngeom)]
    visual = [g for g, n in enumerate(names) if n.startswith("visual_")]
    hulls = [g for g, n in enumerate(names) if "_hull_" in n]
    assert len(visual) == len([f for f in assets.entry["files"] if "_hull_" not in f and f.endswith(".stl")])
    assert len(hulls) == sum(assets.entry["hulls"].values())
    # Visual meshes: rendered, never colliding, massless, not among the contact geoms.
    assert all(m.geom_type[g] == MESH and m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0 for g in visual)
    assert set(m.geom_group[visual]) == {VISUAL_GROUP}
    assert not set(visual) & (set(ids.source_geoms) | set(ids.target_geoms))
    # Hulls collide with the mating contact parameters; the fixture's are in target_bulk.
    assert set(hulls) <= set(ids.source_geoms) | set(ids.target_geoms)
    np.testing.assert_array_equal(m.geom_solref[hulls], np.tile(physics.mating_solref, (len(hulls), 1)))
    fixture_hulls = [g for g in hulls if names[g].startswith("target_")]
    assert len(fixture_hulls) == assets.entry["hulls"]["fixture"]
    assert {m.body(m.geom_bodyid[g]).name for g in fixture_hulls} == {"target_bulk"}
    part_hulls = [g for g in hulls if not names[g].startswith("target_")]
    assert {m.body(m.geom_bodyid[g]).name for g in part_hulls} <= {"source_bulk"}
    assert {m.body(m.geom_bodyid[g]).name for g in visual} <= {"source", "target_visual"}
    # The exact pieces are all there, hidden behind the visuals.
    exact = [g for g in ids.source_geoms if g not in hulls] + [g for g in ids.target_geoms if g not in hulls]
    assert len(exact) == len([p for p in [*part_pieces(spec), *fixture_pieces(spec)] if p.collides])
    assert set(m.geom_group[exact]) | set(m.geom_group[hulls]) == {COLLISION_GROUP}


def test_bulk_hulls_carry_no_mass():
    """The part's mass properties stay those of its exact pieces (docs/assets.md)."""
    spec = plug()
    m, _ = _model(spec)
    ids = SceneIds.of(m)
    assert m.body_mass[ids.source_body] == pytest.approx(part_mass_kg(spec), rel=1e-9)


def test_rounded_part_collides_as_its_pieces_and_weighs_as_the_block():
    """MetalPart's edge break: the rounded block's boxes and capsules collide and carry no
    mass; the sharp block carries the mass and never collides."""
    spec = make_spec("MetalPart", 0.08)
    m, _ = _model(spec)
    ids = SceneIds.of(m)
    mass_geom = m.geom("part_mass").id
    assert m.geom_contype[mass_geom] == m.geom_conaffinity[mass_geom] == 0
    assert mass_geom not in ids.source_geoms
    assert {int(m.geom_type[g]) for g in ids.source_geoms} == {int(mujoco.mjtGeom.mjGEOM_BOX), int(mujoco.mjtGeom.mjGEOM_CAPSULE)}
    assert len(ids.source_geoms) == 11
    assert m.body_mass[ids.source_body] == pytest.approx(part_mass_kg(spec), rel=1e-12)


def test_a_spec_without_assets_is_its_exact_pieces_shown():
    spec = make_spec("MetalPart", 0.05)
    m, _ = _model(spec)
    ids = SceneIds.of(m)
    colliding_part = [p for p in part_pieces(spec) if p.collides]
    assert len(ids.target_geoms) == len(fixture_pieces(spec)) and len(ids.source_geoms) == len(colliding_part)
    assert set(m.geom_group[np.r_[ids.source_geoms, ids.target_geoms]]) == {0}
    assert not any(m.geom(g).name.startswith("visual_") for g in range(m.ngeom))


@pytest.mark.parametrize("name", ["Plug", "MetalPart-0.01mm", "USBC"])
def test_fragments_load_on_their_own(name):
    """Each MJCF fragment is a model MuJoCo compiles alone (for viewing the assets)."""
    spec = {"Plug": plug(), "USBC": make_spec("USBC"), "MetalPart-0.01mm": make_spec("MetalPart", 0.01)}[name]
    assets = find_assets(spec)
    m = mujoco.MjModel.from_xml_path(str(assets.fragment))
    assert m.nmesh == len([f for f in assets.entry["files"] if f.endswith(".stl")])


def _wrist_pixels(m, d, points):
    """Pixels (u, v) of world points in the wrist camera rendered at 1280 x 720, and their depth."""
    from insertbench.sim.camera import camera_pose_cv, intrinsics

    cam = m.camera("wrist").id
    T_c_b = np.linalg.inv(camera_pose_cv(m, d, cam))
    p = (T_c_b[:3, :3] @ np.asarray(points).T).T + T_c_b[:3, 3]
    uvw = (intrinsics(m, cam, 1280, 720) @ p.T).T
    return uvw[:, :2] / uvw[:, 2:], p[:, 2]


def test_wrist_camera_rides_on_the_gripper_and_sees_the_grasp():
    """Mounted as on ALOHA 2 (a D405 on the gripper, 58 deg vertical FOV): the tool-centre
    point, both pads and the held part's tip are in its image, 7-50 cm away (the D405's range)."""
    import gymnasium as gym

    import insertbench  # noqa: F401

    env = gym.make("InsertBench/MetalPart-0.08mm-v1", pose_noise="none").unwrapped
    env.reset(seed=0)
    m, d = env.model, env.data
    cam = m.camera("wrist").id
    assert m.body(m.cam_bodyid[cam]).name == "gripper"
    assert m.cam_fovy[cam] == pytest.approx(58.0)
    points = [d.site_xpos[m.site("ee").id], d.site_xpos[m.site("source_tip").id],
              d.geom_xpos[m.geom("left_pad").id], d.geom_xpos[m.geom("right_pad").id]]
    uv, depth = _wrist_pixels(m, d, points)
    assert np.all((uv >= 0) & (uv <= (1280, 720))), uv
    assert np.all((depth > 0.07) & (depth < 0.5)), depth
    # The image is centred across the jaw: the pads lie either side of its vertical midline.
    assert (uv[2, 0] - 640) * (uv[3, 0] - 640) < 0
    env.close()


def test_wrist_camera_changes_no_physics():
    """A seeded expert episode's joint trajectory is bit for bit the same with the wrist
    camera removed from the model: a camera is not part of the dynamics."""
    import gymnasium as gym

    import insertbench  # noqa: F401
    from insertbench.expert import ScriptedExpert
    from insertbench.sim.scene import build_spec

    env = gym.make("InsertBench/MetalPart-0.08mm-v1", pose_noise="none").unwrapped
    _, info = env.reset(seed=3)
    m, d = env.model, env.data
    state_kind = mujoco.mjtState.mjSTATE_INTEGRATION
    start = np.empty(mujoco.mj_stateSize(m, state_kind))
    mujoco.mj_getState(m, d, start, state_kind)
    expert = ScriptedExpert(env.control_hz)
    ctrls, qpos = [], []
    for _ in range(40):
        _, _, _, _, info = env.step(expert.act(info))
        ctrls.append(d.ctrl.copy())
        qpos.append(d.qpos.copy())

    s = build_spec(env.task_spec, env.physics)
    s.delete(s.camera("wrist"))
    bare = s.compile()
    assert bare.ncam == m.ncam - 1 and bare.nq == m.nq
    db = mujoco.MjData(bare)
    mujoco.mj_setState(bare, db, start, state_kind)
    db.mocap_pos[:], db.mocap_quat[:] = d.mocap_pos, d.mocap_quat  # the target does not move
    replay = []
    for ctrl in ctrls:
        db.ctrl[:] = ctrl
        mujoco.mj_step(bare, db, env.physics.n_substeps)
        replay.append(db.qpos.copy())
    np.testing.assert_array_equal(np.array(replay), np.array(qpos))
    env.close()


# A Plug pin (cylinder, r 2 mm) and a bore chamfer facet box, in world poses recorded from a
# pose-servo episode (Plug-v1 id 27, t = 3.96 s) where MuJoCo's multi-contact gave them two
# 3.4 mm contacts. Sampling the box's volume puts them 9.4 um into each other.
_PIN = ("0.002 0.0075", "0.2905501866954816 0.01450679050861414 0.030492990693122578",
        "0.99677104957649 0.0018545649051168738 -0.0009145258103296441 0.08026953941400626")
_FACET = ("0.00035355339059327376 0.00032009706091078383 0.00017677669529663688",
          "0.289474671077632 0.014268661004400756 0.022625",
          "0.7578448659615523 -0.2188774973323054 -0.3139096216560954 -0.5284170225579325")


def _pin_on_facet_depths_um(disableflags: int) -> list[float]:
    xml = f"""<mujoco><worldbody>
      <geom type="box" size="{_FACET[0]}" pos="{_FACET[1]}" quat="{_FACET[2]}"/>
      <body pos="{_PIN[1]}" quat="{_PIN[2]}"><freejoint/><geom type="cylinder" size="{_PIN[0]}"/></body>
    </worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.disableflags = disableflags
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return [-c.dist * 1e6 for c in d.contact[:d.ncon]]


def test_scenes_with_cylinder_pins_collide_them_without_multicontact():
    """Plug's pins are cylinders: its scene turns MuJoCo's multi-contact off, which gives a
    cylinder on a small box a contact as deep as the pin is wide (the recorded pair: over
    3 mm where the parts overlap by about 10 um). The scenes without cylinders keep it."""
    specs = {env_id: make_spec(**kwargs) for env_id, kwargs in registered_ids().items()}
    flags = {env_id: _model(spec)[0].opt.disableflags for env_id, spec in specs.items()}
    no_multiccd = int(mujoco.mjtDisableBit.mjDSBL_MULTICCD)
    for env_id, spec in specs.items():
        has_pins = any(isinstance(p, Cylinder) for p in part_pieces(spec))
        assert bool(flags[env_id] & no_multiccd) == has_pins, env_id
    assert flags["InsertBench/Plug-v1"] & no_multiccd

    plug_depths = _pin_on_facet_depths_um(flags["InsertBench/Plug-v1"])
    assert plug_depths and max(plug_depths) < 20.0, plug_depths  # the overlap, not the pin's width
    # The MuJoCo behaviour the flag avoids (4.0.1, 4.1.0): when this fails, multi-contact
    # collides the pair right and the flag can go (docs/physics.md).
    assert max(_pin_on_facet_depths_um(0)) > 1000.0
