"""Coincident contacts at seams: does a contact point found twice make the contact stiffer?

The fixture's wall and chamfer boxes share the bore's lower chamfer edge, and the part's
rounded block is boxes and capsules whose surfaces meet along its seams (geometry/boxes.py).
A part edge on such a line makes one contact per geom pair, at the same point with the
same normal. MuJoCo solves each as its own soft constraint, so N coincident contacts are
N rows. With the mating contacts' impedance near 1 (solimp 0.999), every row tracks the
same reference acceleration, and N rows stop an impact as one does. Only the static
residual depth, which the rows' regularisation sets, falls as 1/N.

The probe shows this on a task's own fixture pieces and contact parameters. A capsule of
the part's edge radius, with the part's mass, is driven at a speed and pressed with a
force into the bore: on a flat wall (2 points, the capsule's ends), on the wall-chamfer
edge (4 points: each end found by the wall box and by the chamfer box), or on that edge
with the chamfer box off (2 points). The capsule moves on slide joints only (its inertia
then plays no part): free, it would roll.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from insertbench.geometry import fixture_pieces, part_mass_kg
from insertbench.geometry.pieces import capsule_between
from insertbench.sim.physics import PhysicsSettings
from insertbench.sim.scene import add_piece
from insertbench.tasks import TaskSpec

PLACES = ("face", "edge", "edge_wall_only")
STANDOFF_M = 1e-6  # the capsule starts this far from the contact, moving at the speed


@dataclass(frozen=True)
class SeamProbe:
    place: str
    contacts: int  # at the end, in steady contact
    max_depth_m: float  # the deepest contact over the run (the impact)
    static_depth_m: float  # the deepest contact at the end
    normal_force_n: float  # summed over the contacts at the end


def _approach(spec: TaskSpec, place: str) -> tuple[np.ndarray, np.ndarray]:
    """The capsule's centre in contact and the unit direction it is driven in (target frame)."""
    r = spec.part_edge_break_mm * 1e-3
    hx, ch = spec.hole_x_mm / 2e3, spec.chamfer_mm * 1e-3
    if place == "face":  # half way down the +x wall
        return np.array([hx - r, 0.0, -spec.insertion_depth_mm * 5e-4]), np.array([1.0, 0.0, 0.0])
    wall_n, chamfer_n = np.array([-1.0, 0.0, 0.0]), np.array([-1.0, 0.0, 1.0]) / math.sqrt(2)
    bisector = (wall_n + chamfer_n) / np.linalg.norm(wall_n + chamfer_n)  # out of the edge
    return np.array([hx, 0.0, -ch]) + r * bisector, -bisector


def _model(spec: TaskSpec, place: str, physics: PhysicsSettings, centre: np.ndarray) -> mujoco.MjModel:
    s = mujoco.MjSpec()
    s.option.timestep, s.option.gravity, s.option.ccd_tolerance = physics.timestep_s, (0, 0, 0), physics.ccd_tolerance
    for name in ("fixture", "steel"):
        s.add_material().name = name
    fixture = s.worldbody.add_body()
    for piece in fixture_pieces(spec):
        geom = add_piece(s, fixture, piece, "fixture", physics, spec.friction)
        if place == "edge_wall_only" and geom.name == "target_chamfer_+x":
            geom.contype = geom.conaffinity = 0
    probe = s.worldbody.add_body()
    probe.name, probe.pos = "probe", centre
    probe.mass, probe.inertia, probe.explicitinertial = part_mass_kg(spec), (1e-6, 1e-6, 1e-6), True
    for axis in np.eye(3):
        joint = probe.add_joint()
        joint.type, joint.axis = mujoco.mjtJoint.mjJNT_SLIDE, axis
    r = spec.part_edge_break_mm * 1e-3
    add_piece(s, probe, capsule_between("edge", "part", (0, -1e-3, 0), (0, 1e-3, 0), r, massless=True),
              "steel", physics, spec.friction)
    return s.compile()


def probe(spec: TaskSpec, place: str, speed_m_s: float, force_n: float, duration_s: float = 0.05) -> SeamProbe:
    """Drive the capsule into ``place`` at ``speed_m_s`` under ``force_n`` for ``duration_s``."""
    if spec.family != "MetalPart":
        raise ValueError(f"the seam probe needs the box bore of a MetalPart task, got {spec.name}")
    if place not in PLACES:
        raise ValueError(f"place must be one of {PLACES}, got {place!r}")
    if spec.part_edge_break_mm <= 0:
        raise ValueError(f"{spec.name} has no edge break: no capsule to probe with")
    if not (speed_m_s >= 0 and force_n > 0 and duration_s > 0):
        raise ValueError(f"need speed >= 0, force > 0 and duration > 0, got {speed_m_s}, {force_n}, {duration_s}")
    physics = PhysicsSettings.for_task(spec)
    centre, direction = _approach(spec, place)
    m = _model(spec, place, physics, centre)
    d = mujoco.MjData(m)
    d.qpos[:] = -direction * STANDOFF_M
    d.qvel[:] = direction * speed_m_s
    d.xfrc_applied[m.body("probe").id, :3] = direction * force_n
    deepest = 0.0
    for _ in range(math.ceil(duration_s / m.opt.timestep)):
        mujoco.mj_step(m, d)
        if d.ncon:
            deepest = max(deepest, -float(d.contact.dist[:d.ncon].min()))
    f6, force = np.zeros(6), 0.0
    for i in range(d.ncon):
        mujoco.mj_contactForce(m, d, i, f6)
        force += f6[0]
    static = -float(d.contact.dist[:d.ncon].min()) if d.ncon else 0.0
    return SeamProbe(place, int(d.ncon), deepest, static, force)
