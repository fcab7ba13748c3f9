"""Compose the MuJoCo model of one task: base scene (arm, table, camera) + fixture + part.

The base scene is ``scene.xml`` beside this file; the task's geometry comes from
``insertbench.geometry`` and is added with MjSpec: the exact mating pieces (generated from
the TaskSpec) and, where the task has shipped assets (``insertbench.geometry.assets``),
their MJCF fragment: visual meshes (rendered, never colliding) and the CoACD hulls of the
non-mating bulk (colliding). With visual meshes present the exact pieces are hidden
(geom group 3). Models are compiled once per (TaskSpec, PhysicsSettings) and cached;
every environment gets its own copy.
"""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass
from importlib import resources

import mujoco
import numpy as np

from insertbench import se3
from insertbench.geometry import fixture_pieces, part_pieces
from insertbench.geometry.assets import COLLISION_GROUP, AssetSet, find_assets
from insertbench.geometry.pieces import Box, Capsule, Cylinder, Prism
from insertbench.sim.physics import PhysicsSettings
from insertbench.tasks import TaskSpec

ARM_JOINTS = ("waist", "shoulder", "elbow", "forearm_roll", "wrist_angle", "wrist_rotate")
RCC_LATERAL_JOINTS = ("rcc_y", "rcc_z")
RCC_TILT_JOINTS = ("rcc_ry", "rcc_rz")
RCC_JOINTS = RCC_LATERAL_JOINTS + RCC_TILT_JOINTS
PAD_TWIST_JOINTS = ("left_pad_twist", "right_pad_twist")  # pad shear: a spring
PAD_SLIP_JOINTS = ("left_pad_slip", "right_pad_slip")  # in series: dry friction at the slip torque
PAD_JOINTS = PAD_TWIST_JOINTS + PAD_SLIP_JOINTS
PAD_SLIP_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)  # MuJoCo's largest impedance: the least creep
COMPLIANCE_JOINTS = RCC_JOINTS + PAD_JOINTS  # passive: at rest in the nominal chain
FINGER_JOINTS = ("left_finger", "right_finger")
ARM_BODIES = ("base_link", "shoulder_link", "upper_arm_link", "upper_forearm_link", "lower_forearm_link",
              "wrist_link", "gripper_link", "rcc_lateral", "gripper", "left_finger", "right_finger",
              "left_pad_layer", "right_pad_layer", "left_pad", "right_pad")
TCP_IN_GRIPPER_X = 0.09  # m, tool-centre point along the approach axis of the gripper body
# The target's child bodies: the exact pieces by role (bore: the walls and chamfer the
# validity rule watches; top face; floor), the bulk hulls of the housing, the visual
# meshes. The part's bulk hulls (cable boot) are in the source's child body source_bulk.
EXACT_TARGET_BODIES = ("target_bore", "target_top", "target_floor")
TARGET_BODIES = EXACT_TARGET_BODIES + ("target_bulk",)  # colliding
FIXTURE_BODIES = TARGET_BODIES + ("target_visual",)  # all of it
SOURCE_BODIES = ("source", "source_bulk")

# Rotation of the ee frame in the source frame for the nominal grasp: the approach axis
# (ee z) points down the part (-source z), the jaw axis (ee y) is source y.
R_SOURCE_EE = np.diag([-1.0, 1.0, -1.0])


def nominal_grasp(spec: TaskSpec) -> np.ndarray:
    """T_s^e of the nominal grasp: tool-centre point on the part axis, grasp_height above the tip."""
    return se3.make_pose(R_SOURCE_EE, (0.0, 0.0, spec.grasp_height_mm * 1e-3))


def _contact(geom: mujoco.MjsGeom, physics: PhysicsSettings, friction: float) -> None:
    """Contact parameters of every colliding part and fixture geom: the mating ones. The
    bulk hulls get them too: they are the same steel or plastic, the finger pads grip the
    part's, and a softer housing would trip the gross-penetration rule when a missed part
    lands on it."""
    geom.solref = physics.mating_solref
    geom.solimp = physics.mating_solimp
    geom.friction = (friction, 0.005, 0.0001)
    geom.margin = 0.0
    geom.condim = 3


def add_piece(s: mujoco.MjSpec, body: mujoco.MjsBody, piece, material: str, physics: PhysicsSettings,
               friction: float):
    """One collision piece as a geom with the mating contact parameters."""
    geom = body.add_geom()
    geom.name = piece.name if piece.role == "part" else f"target_{piece.name}"
    if isinstance(piece, Box):
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = piece.half_size
    elif isinstance(piece, (Cylinder, Capsule)):
        geom.type = mujoco.mjtGeom.mjGEOM_CYLINDER if isinstance(piece, Cylinder) else mujoco.mjtGeom.mjGEOM_CAPSULE
        geom.size = (piece.radius, piece.half_length, 0.0)
    elif isinstance(piece, Prism):
        mesh = s.add_mesh()
        mesh.name = f"mesh_{geom.name}"
        mesh.uservert = piece.vertices().ravel().tolist()
        geom.type = mujoco.mjtGeom.mjGEOM_MESH
        geom.meshname = mesh.name
    else:
        raise TypeError(f"unknown piece {piece!r}")
    if not isinstance(piece, Prism):  # a mesh keeps its vertices where they are
        geom.pos = piece.pos
        geom.quat = se3.rot_to_quat(np.array(piece.rotation))
    geom.material = material
    _contact(geom, physics, friction)
    if not piece.collides:  # a mass-only piece
        geom.contype = geom.conaffinity = 0
    return geom


def _add_assets(s: mujoco.MjSpec, assets: AssetSet, spec: TaskSpec, physics: PhysicsSettings) -> None:
    """The fragment's materials, meshes and geoms, into the bodies of the same names."""
    fragment = mujoco.MjSpec.from_file(str(assets.fragment))
    known = {m.name for m in s.materials}
    for mat in fragment.materials:
        if mat.name not in known:
            new = s.add_material()
            new.name, new.rgba, new.specular, new.shininess = mat.name, mat.rgba, mat.specular, mat.shininess
    for mesh in fragment.meshes:
        new = s.add_mesh()
        new.name, new.file = mesh.name, str(assets.fragment.parent / mesh.file)
    for body in ("target_visual", "target_bulk", "source", "source_bulk"):
        for g in fragment.body(body).geoms:
            geom = s.body(body).add_geom()
            geom.name, geom.type, geom.meshname, geom.group = g.name, g.type, g.meshname, g.group
            geom.contype, geom.conaffinity = g.contype, g.conaffinity
            if g.contype == 0 and g.conaffinity == 0:  # visual
                geom.material, geom.density = g.material, 0.0
            else:  # bulk hull: collides, carries no mass (the part's mass properties stay the
                # exact pieces', on which the physics contract was measured: docs/assets.md)
                geom.material = "steel" if body == "source_bulk" else "fixture"
                geom.density = 0.0
                _contact(geom, physics, spec.friction)


@dataclass(frozen=True)
class SceneIds:
    """Indices into the compiled model, looked up once."""

    arm_qpos: np.ndarray
    arm_dof: np.ndarray
    compliance_qpos: np.ndarray  # the module's and the pad pivots' joints this mode has
    finger_qpos: np.ndarray
    source_qpos: int
    source_dof: int
    source_body: int
    target_body: int
    target_mocap: int
    ee_site: int
    camera: int  # the front camera
    wrist_camera: int
    arm_actuators: np.ndarray
    grip_actuator: int
    bore_sensor: int  # sensordata address: (found, dist)
    wrist_ft_sensor: int  # sensordata address: force (3) then torque (3), site frame
    any_sensor: int
    source_geoms: np.ndarray
    target_geoms: np.ndarray
    bore_geoms: np.ndarray

    @classmethod
    def of(cls, m: mujoco.MjModel) -> "SceneIds":
        jid = lambda n: m.joint(n).id  # noqa: E731
        joint_names = {m.joint(j).name for j in range(m.njnt)}
        present = lambda names: [n for n in names if n in joint_names]  # noqa: E731
        colliding = (m.geom_contype != 0) | (m.geom_conaffinity != 0)  # not the visual meshes
        body_geoms = lambda b: np.flatnonzero((m.geom_bodyid == m.body(b).id) & colliding)  # noqa: E731
        target_children = [m.body(n).id for n in TARGET_BODIES]
        source_bodies = [m.body(n).id for n in SOURCE_BODIES]
        return cls(
            arm_qpos=np.array([m.jnt_qposadr[jid(n)] for n in ARM_JOINTS]),
            arm_dof=np.array([m.jnt_dofadr[jid(n)] for n in ARM_JOINTS]),
            compliance_qpos=np.array([m.jnt_qposadr[m.joint(n).id] for n in present(COMPLIANCE_JOINTS)], dtype=int),
            finger_qpos=np.array([m.jnt_qposadr[jid(n)] for n in FINGER_JOINTS]),
            source_qpos=int(m.jnt_qposadr[jid("source")]),
            source_dof=int(m.jnt_dofadr[jid("source")]),
            source_body=m.body("source").id,
            target_body=m.body("target").id,
            target_mocap=int(m.body_mocapid[m.body("target").id]),
            ee_site=m.site("ee").id,
            camera=m.camera("front").id,
            wrist_camera=m.camera("wrist").id,
            arm_actuators=np.array([m.actuator(n).id for n in ARM_JOINTS]),
            grip_actuator=m.actuator("grip").id,
            bore_sensor=int(m.sensor_adr[m.sensor("bore_contact").id]),
            wrist_ft_sensor=int(m.sensor_adr[m.sensor("wrist_force").id]),
            any_sensor=int(m.sensor_adr[m.sensor("any_contact").id]),
            source_geoms=np.flatnonzero(np.isin(m.geom_bodyid, source_bodies) & colliding),
            target_geoms=np.flatnonzero(np.isin(m.geom_bodyid, target_children) & colliding),
            bore_geoms=body_geoms("target_bore"),
        )


def set_part_poses(d: mujoco.MjData, ids: SceneIds, T_base_target: np.ndarray, T_base_source: np.ndarray) -> None:
    """Write the target's mocap pose and the source's free-joint pose into ``d`` (no forward)."""
    d.mocap_pos[ids.target_mocap] = T_base_target[:3, 3]
    d.mocap_quat[ids.target_mocap] = se3.rot_to_quat(T_base_target[:3, :3])
    d.qpos[ids.source_qpos:ids.source_qpos + 3] = T_base_source[:3, 3]
    d.qpos[ids.source_qpos + 3:ids.source_qpos + 7] = se3.rot_to_quat(T_base_source[:3, :3])


def _spring(joint: mujoco.MjsJoint, stiffness: float, damping: float) -> None:
    """A linear spring-damper on ``joint`` (MjSpec takes polynomial coefficients)."""
    joint.stiffness = (stiffness, 0.0, 0.0)
    joint.damping = (damping, 0.0, 0.0)


def _apply_compliance(s: mujoco.MjSpec, spec: TaskSpec, physics: PhysicsSettings) -> None:
    """The compliance mode's table into the spec: servo gains and joint damping; the
    module's springs with its centre at the nominal part tip, or no module; the pads' twist
    spring and, in series, their slip joint's dry friction at the slip torque (stick, then
    slip), or rigid pads. A body whose joints are deleted is welded to its parent."""
    table = physics.compliance
    for name, kp, damping in zip(ARM_JOINTS, table.servos.kp, table.servos.damping):
        act = s.actuator(name)
        act.gainprm[0], act.biasprm[1] = kp, -kp
        s.joint(name).damping = (damping, 0.0, 0.0)  # MjSpec: polynomial coefficients
    module = table.module
    if module is None:
        for name in RCC_JOINTS:
            s.delete(s.joint(name))
    else:
        tip_x = TCP_IN_GRIPPER_X + spec.grasp_height_mm * 1e-3  # the tool-centre point is between the pads
        for name in RCC_LATERAL_JOINTS:
            _spring(s.joint(name), module.lateral_n_per_m, module.lateral_damping)
        for name in RCC_TILT_JOINTS:
            s.joint(name).pos = (tip_x, 0.0, 0.0)
            _spring(s.joint(name), module.tilt_nm_per_rad, module.tilt_damping)
    pads = table.pads
    if pads is None:
        for name in PAD_JOINTS:
            s.delete(s.joint(name))
        return
    k = pads.twist_stiffness_per_pad(spec)
    for name in PAD_TWIST_JOINTS:
        _spring(s.joint(name), k, k * pads.damping_time_s)
    for name in PAD_SLIP_JOINTS:
        s.joint(name).frictionloss = pads.slip_torque_per_pad(spec, physics.grip_force_n)
        # MuJoCo's dry friction is a soft constraint that creeps under a steady load: as
        # stiff as the mating contacts and at MuJoCo's largest impedance, the pads creep
        # 4 % of their elastic twist in 1.5 s (benchmarks/compliance.py).
        s.joint(name).solref_friction = physics.mating_solref
        s.joint(name).solimp_friction = PAD_SLIP_SOLIMP


def build_spec(spec: TaskSpec, physics: PhysicsSettings) -> mujoco.MjSpec:
    """The MjSpec of the task's scene (not compiled)."""
    xml = resources.files("insertbench.sim").joinpath("scene.xml").read_text()
    s = mujoco.MjSpec.from_string(xml)
    s.modelname = f"insertbench_{spec.name}"
    s.option.timestep = physics.timestep_s
    s.option.ccd_tolerance = physics.ccd_tolerance
    part = part_pieces(spec)
    if any(isinstance(piece, Cylinder) for piece in part):
        # MuJoCo's multi-contact (4.0.1 and 4.1.0) can give a cylinder against a small box a
        # contact as deep as the cylinder is wide: a Plug pin on a chamfer facet box overlapping
        # it by 11 um got two 3.4 mm contacts with a sideways normal and 31 N of push
        # (tests/sim/test_scene.py). Without it, each pair's one contact is the exact
        # penetration (GJK-EPA); the many facet boxes around a pin still give it many contacts.
        s.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_MULTICCD

    for name in ARM_BODIES:
        s.body(name).gravcomp = 1.0
    _apply_compliance(s, spec, physics)
    s.equality("finger_coupling").solref = physics.mating_solref
    for pad in ("left_pad", "right_pad"):  # as stiff as the mating contacts: soft pads creep
        s.geom(pad).solref = physics.mating_solref
        s.geom(pad).solimp = physics.mating_solimp
        s.geom(pad).friction = (spec.finger_friction, 0.005, 0.0001)

    assets = find_assets(spec)
    target_bodies = {role: s.body(f"target_{role}") for role in ("bore", "top", "floor")}
    for piece in fixture_pieces(spec):
        geom = add_piece(s, target_bodies[piece.role], piece, "fixture", physics, spec.friction)
        if assets is not None:
            geom.group = COLLISION_GROUP

    source = s.body("source")
    for piece in part:
        geom = add_piece(s, source, piece, "steel", physics, spec.friction)
        geom.density = 0.0 if piece.massless else piece.density or spec.part_density_kg_m3
        if assets is not None or not piece.collides:
            geom.group = COLLISION_GROUP
    if assets is not None:
        _add_assets(s, assets, spec, physics)
    return s


@functools.lru_cache(maxsize=16)
def _compiled(spec: TaskSpec, physics: PhysicsSettings) -> mujoco.MjModel:
    return build_spec(spec, physics).compile()


def build_model(spec: TaskSpec, physics: PhysicsSettings) -> mujoco.MjModel:
    """A fresh copy of the compiled model of ``spec`` (compiled once per process)."""
    return copy.deepcopy(_compiled(spec, physics))
