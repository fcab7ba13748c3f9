"""TaskSpec and PhysicsSettings invariants, read from the numbers alone.

Expected values are written out here from the module's own statements (tasks.py,
physics.py docstrings), not recomputed with the code under test.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from insertbench.sim.physics import PhysicsSettings
from insertbench.tasks import (
    METAL_PART_CLEARANCES_MM,
    SPLITS,
    PlacementRange,
    TaskSpec,
    make_spec,
    metal_part,
    registered_ids,
    resolve_tasks,
    usbc,
)

CLEARANCES_MM = (0.28, 0.08, 0.05, 0.03, 0.02, 0.0199, 0.01, 0.0, -0.01, -0.05)


# ------------------------------------------------------------------ geometry numbers
@pytest.mark.parametrize("clearance_mm", CLEARANCES_MM)
def test_hole_is_part_plus_clearance(clearance_mm):
    spec = metal_part(clearance_mm)
    assert spec.clearance_mm == clearance_mm
    assert spec.part_x_mm == 12.0 and spec.part_y_mm == 8.0
    assert spec.hole_x_mm == pytest.approx(12.0 + clearance_mm, abs=1e-12)
    assert spec.hole_y_mm == pytest.approx(8.0 + clearance_mm, abs=1e-12)
    # Total clearance per axis, per-side gap is half of it.
    assert spec.hole_x_mm - spec.part_x_mm == pytest.approx(clearance_mm, abs=1e-12)
    assert spec.hole_y_mm - spec.part_y_mm == pytest.approx(clearance_mm, abs=1e-12)
    assert spec.gap_mm == pytest.approx(clearance_mm / 2, abs=1e-15)
    assert 2 * spec.gap_mm == pytest.approx(spec.hole_x_mm - spec.part_x_mm, abs=1e-12)


def test_nominal_metal_part_numbers():
    spec = metal_part(0.08)
    assert spec.name == "MetalPart-0.08mm"
    assert spec.insertion_depth_mm == 15.0
    assert spec.chamfer_mm == 0.8
    assert spec.part_length_mm == 24.0
    assert 0 < spec.grasp_height_mm < spec.part_length_mm
    assert spec.chamfer_mm < spec.insertion_depth_mm


# ------------------------------------------------------------------ validation
def test_clearance_floor_is_minus_0_05_mm():
    assert metal_part(-0.05).clearance_mm == -0.05  # the limit itself is supported
    for bad in (-0.0500001, -0.06, -1.0):
        with pytest.raises(ValueError, match="clearance"):
            metal_part(bad)


@pytest.mark.parametrize("bad", [2.0001, 500, 1e6, math.inf, -math.inf, math.nan, True, "0.1", None])
def test_clearance_must_be_a_finite_number_within_the_modelled_range(bad):
    # 500 and 1e6 built holes the part fell into ("succeeded"); True was 1 mm.
    with pytest.raises(ValueError, match="clearance"):
        metal_part(bad)
    assert metal_part(2.0).gap_mm == 1.0 == metal_part(2.0).success_lateral_mm  # the widest supported
    assert metal_part(np.float32(0.5)).clearance_mm == 0.5


@pytest.mark.parametrize("depth_mm", [7.999, 5.0, 0.0, -3.0])
def test_validate_rejects_shallow_holes(depth_mm):
    spec = dataclasses.replace(metal_part(0.08), insertion_depth_mm=depth_mm)
    with pytest.raises(ValueError, match="insertion_depth"):
        spec.validate()


def test_validate_accepts_the_minimum_depth():
    dataclasses.replace(metal_part(0.08), insertion_depth_mm=8.0).validate()


@pytest.mark.parametrize("grasp_mm", [0.0, -1.0, 24.0, 24.001, 30.0])
def test_validate_rejects_a_grasp_off_the_part(grasp_mm):
    spec = dataclasses.replace(metal_part(0.08), grasp_height_mm=grasp_mm)
    with pytest.raises(ValueError, match="grasp_height"):
        spec.validate()


@pytest.mark.parametrize("grasp_mm", [0.001, 12.0, 23.999])
def test_validate_accepts_a_grasp_on_the_part(grasp_mm):
    dataclasses.replace(metal_part(0.08), grasp_height_mm=grasp_mm).validate()


def test_validate_rejects_a_chamfer_deeper_than_the_hole():
    with pytest.raises(ValueError, match="chamfer"):
        dataclasses.replace(metal_part(0.08), chamfer_mm=15.0).validate()


def test_validate_rejects_missing_splits():
    spec = metal_part(0.08)
    partial = dataclasses.replace(spec, splits=tuple((n, r) for n, r in spec.splits if n != "ood"))
    with pytest.raises(ValueError, match="ood"):
        partial.validate()


# ------------------------------------------------------------------ splits
def test_unknown_split_raises():
    spec = metal_part(0.08)
    with pytest.raises(ValueError, match="bogus"):
        spec.placement("bogus")
    assert [name for name, _ in spec.splits] == list(SPLITS) == ["train", "id", "ood"]
    for name in SPLITS:
        assert isinstance(spec.placement(name), PlacementRange)


def test_train_split_ranges():
    train = metal_part(0.08).placement("train")
    assert train.target_offset_mm == 0.0  # the target is fixed in training
    assert train.target_yaw_deg == 0.0
    assert train.source_radius_mm == (0.0, 30.0)
    assert train.source_height_mm == (40.0, 60.0)
    assert train.source_yaw_deg == 15.0
    assert train.source_tilt_deg == 5.0
    assert (train.grasp_lateral_mm, train.grasp_axial_mm, train.grasp_angle_deg) == (1.0, 2.0, 3.0)


def test_in_distribution_split_moves_only_the_target():
    spec = metal_part(0.08)
    train, ind = spec.placement("train"), spec.placement("id")
    assert ind.target_offset_mm == 30.0
    assert ind.target_yaw_deg == 15.0
    # Everything else is the training distribution.
    assert dataclasses.replace(ind, target_offset_mm=0.0, target_yaw_deg=0.0) == train


def test_out_of_distribution_split_ranges():
    spec = metal_part(0.08)
    train, ood = spec.placement("train"), spec.placement("ood")
    assert ood.target_offset_mm == 80.0
    assert ood.target_yaw_deg == 45.0
    assert ood.source_radius_mm == (30.0, 60.0)  # an annulus outside the training disc
    assert ood.source_radius_mm[0] >= train.source_radius_mm[1]
    assert ood.source_height_mm == (60.0, 90.0)
    assert ood.source_height_mm[0] >= train.source_height_mm[1]
    assert ood.source_yaw_deg == 30.0
    assert ood.source_tilt_deg == train.source_tilt_deg == 5.0
    # Grasp offsets doubled.
    assert ood.grasp_lateral_mm == 2 * train.grasp_lateral_mm
    assert ood.grasp_axial_mm == 2 * train.grasp_axial_mm
    assert ood.grasp_angle_deg == 2 * train.grasp_angle_deg


@pytest.mark.parametrize("split", SPLITS)
def test_split_ranges_are_well_formed(split):
    rng = metal_part(0.01).placement(split)
    for lo, hi in (rng.source_radius_mm, rng.source_height_mm):
        assert 0 <= lo < hi
    for value in (rng.target_offset_mm, rng.target_yaw_deg, rng.source_yaw_deg, rng.source_tilt_deg,
                  rng.grasp_lateral_mm, rng.grasp_axial_mm, rng.grasp_angle_deg):
        assert value >= 0


# ------------------------------------------------------------------ registry and make_spec
def test_registered_ids_are_the_six_tasks_in_order_of_difficulty():
    ids = registered_ids()
    assert METAL_PART_CLEARANCES_MM == (0.28, 0.08, 0.03, 0.01)
    assert list(ids) == [
        "InsertBench/Plug-v1",
        "InsertBench/MetalPart-0.28mm-v1",
        "InsertBench/MetalPart-0.08mm-v1",
        "InsertBench/MetalPart-0.03mm-v1",
        "InsertBench/MetalPart-0.01mm-v1",
        "InsertBench/USBC-v1",
    ]
    for env_id, kwargs in ids.items():
        if kwargs["task"] != "MetalPart":
            assert env_id == f"InsertBench/{kwargs['task']}-v1"
            continue
        clearance = kwargs["clearance_mm"]
        assert env_id == f"InsertBench/MetalPart-{clearance:g}mm-v1"
        assert make_spec(**kwargs).clearance_mm == clearance


def test_make_spec():
    assert make_spec("MetalPart", 0.08) == metal_part(0.08)
    assert make_spec("MetalPart", 0.03).clearance_mm == 0.03
    with pytest.raises(ValueError, match="Nope"):
        make_spec("Nope")
    with pytest.raises(ValueError, match="Nope"):
        make_spec("Nope", 0.08)
    with pytest.raises(ValueError, match="clearance_mm"):
        make_spec("MetalPart")
    with pytest.raises(ValueError):
        make_spec("MetalPart", -0.2)


# ------------------------------------------------------------------ spec_hash
def test_spec_hash_is_stable_for_equal_specs():
    a, b = metal_part(0.08), metal_part(0.08)
    assert a is not b and a == b
    assert a.spec_hash() == b.spec_hash()
    assert a.spec_hash() == a.spec_hash()
    assert len(a.spec_hash()) == 16 and int(a.spec_hash(), 16) >= 0
    assert make_spec("MetalPart", 0.08).spec_hash() == a.spec_hash()
    # A copy with the same numbers (a fresh but equal splits tuple) hashes the same.
    assert dataclasses.replace(a, splits=tuple(dict(a.splits).items())).spec_hash() == a.spec_hash()


def _numeric_fields(obj):
    return [f.name for f in dataclasses.fields(obj) if isinstance(getattr(obj, f.name), (int, float))]


def test_spec_hash_changes_with_every_number():
    base = metal_part(0.08)
    reference = base.spec_hash()
    names = _numeric_fields(base)
    assert len(names) >= 18  # every TaskSpec number is covered below
    seen = {reference}
    for name in names:
        value = getattr(base, name)
        for changed_value in (value * 1.5 + 0.25, value + 1e-9):
            changed = dataclasses.replace(base, **{name: changed_value})
            h = changed.spec_hash()
            assert h != reference, (name, changed_value)
            seen.add(h)
    assert len(seen) == 1 + 2 * len(names)  # all distinct
    assert metal_part(0.01).spec_hash() != reference


def test_spec_hash_changes_with_every_placement_number():
    base = metal_part(0.08)
    reference = base.spec_hash()
    for split in SPLITS:
        rng = base.placement(split)
        for f in dataclasses.fields(rng):
            value = getattr(rng, f.name)
            new = (value[0], value[1] + 1.0) if isinstance(value, tuple) else value + 1.0
            new_rng = dataclasses.replace(rng, **{f.name: new})
            splits = tuple((n, new_rng if n == split else r) for n, r in base.splits)
            assert dataclasses.replace(base, splits=splits).spec_hash() != reference, (split, f.name)


# ------------------------------------------------------------------ PhysicsSettings
@pytest.mark.parametrize("control_hz", [30.0, 20.0, 50.0, 7.0, 100.0, 333.0, 1000.0])
@pytest.mark.parametrize("clearance_mm", [0.28, 0.1, 0.0999, 0.08, 0.03, 0.02, 0.0199, 0.01, 0.0, -0.01, -0.05])
def test_physics_settings_for_task(clearance_mm, control_hz):
    spec = metal_part(clearance_mm)
    physics = PhysicsSettings.for_task(spec, control_hz)
    n, dt = physics.n_substeps, physics.timestep_s
    assert isinstance(n, int) and n >= 1
    # An integer number of substeps makes exactly one control period.
    assert abs(n * dt - 1.0 / control_hz) <= 1e-15
    assert abs(physics.control_dt_s - 1.0 / control_hz) <= 1e-15
    gap_mm = clearance_mm / 2
    timeconst = 0.125e-3 if 0 < gap_mm < 0.02 else 0.5e-3 if gap_mm < 0.05 else 1e-3  # by the per-side gap
    max_dt = timeconst / 4  # four steps per contact time constant (MuJoCo's floor is two)
    assert dt <= max_dt * (1 + 1e-12)
    # ... and the coarsest such timestep: one substep fewer would exceed the limit.
    if n > 1:
        assert 1.0 / (control_hz * (n - 1)) > max_dt
    # Mating contacts: the gap's time constant, critically damped.
    assert physics.mating_solref == (timeconst, 1.0)
    assert physics.mating_solimp == (0.999, 0.999, 0.001, 0.5, 2.0)


def test_physics_settings_default_is_30_hz():
    physics = PhysicsSettings.for_task(metal_part(0.28))
    assert physics.n_substeps == 134  # ceil(1 / (30 Hz * 0.25 ms)) = ceil(133.3)
    assert physics.timestep_s == pytest.approx(1.0 / 4020.0, rel=1e-15)
    for tight in (metal_part(0.08), metal_part(0.05), usbc()):  # per-side gaps 40, 25, 45 um
        assert PhysicsSettings.for_task(tight).n_substeps == 267  # ceil(1 / (30 Hz * 0.125 ms)) = ceil(266.7)
    for tightest in (metal_part(0.03), metal_part(0.01)):  # 15 and 5 um
        assert PhysicsSettings.for_task(tightest).n_substeps == 1067  # ceil(1 / (30 Hz * 0.03125 ms)) = ceil(1066.7)


def test_a_finer_step_keeps_the_contact_stiffness():
    coarse = PhysicsSettings.for_task(metal_part(0.08))
    fine = PhysicsSettings.for_task(metal_part(0.08), max_timestep_s=0.05e-3)
    assert fine.timestep_s < coarse.timestep_s / 2
    assert fine.mating_solref == coarse.mating_solref == (0.5e-3, 1.0)


def test_physics_settings_explicit_max_timestep():
    physics = PhysicsSettings.for_task(metal_part(0.08), 30.0, max_timestep_s=0.1e-3)
    assert physics.n_substeps == 334  # ceil(1 / (30 Hz * 0.1 ms)) = ceil(333.3)
    assert physics.timestep_s <= 0.1e-3
    assert abs(physics.control_dt_s - 1 / 30) <= 1e-15


@pytest.mark.parametrize("max_timestep_s", [0.0, -1e-4, 0.1, 0.26e-3, 0.51e-3, math.nan, math.inf, True])
def test_physics_settings_refuse_a_timestep_coarser_than_the_contracts(max_timestep_s):
    # 0 divided by zero; 0.1 gave one 33 ms substep per control step: invalid contacts.
    with pytest.raises(ValueError, match="max_timestep_s"):
        PhysicsSettings.for_task(metal_part(0.08), 30.0, max_timestep_s=max_timestep_s)
    with pytest.raises(ValueError, match="max_timestep_s"):
        PhysicsSettings.for_task(metal_part(0.01), 30.0, max_timestep_s=0.04e-3)  # 0.03125 ms below 0.02 mm


@pytest.mark.parametrize("control_hz", [0.0, -30.0, -1e-9, math.nan, math.inf, True])
def test_physics_settings_rejects_non_positive_rates(control_hz):
    with pytest.raises(ValueError, match="control_hz"):
        PhysicsSettings.for_task(metal_part(0.08), control_hz)


def test_compiled_model_uses_the_physics_settings():
    """The scene reads the settings: model timestep and every mating geom's solref."""
    from insertbench.sim.scene import SceneIds, build_model

    spec = metal_part(0.01)
    physics = PhysicsSettings.for_task(spec, 30.0)
    m = build_model(spec, physics)
    ids = SceneIds.of(m)
    assert m.opt.timestep == physics.timestep_s
    geoms = np.concatenate([ids.source_geoms, ids.target_geoms])
    # 13 exact pieces, plus the CoACD hulls of the base plate shipped in assets/.
    exact = [g for g in ids.target_geoms if m.body(m.geom_bodyid[g]).name != "target_bulk"]
    assert len(exact) == 13 and len(ids.target_geoms) > 13 and len(ids.source_geoms) >= 1
    np.testing.assert_array_equal(m.geom_solref[geoms], np.tile(physics.mating_solref, (len(geoms), 1)))
    assert physics.mating_solref[0] == pytest.approx(4 * physics.timestep_s, rel=1e-3)
    np.testing.assert_allclose(m.geom_solimp[geoms], np.tile(physics.mating_solimp, (len(geoms), 1)))


def test_taskspec_is_hashable_and_frozen():
    spec = metal_part(0.08)
    assert hash(spec) == hash(metal_part(0.08))
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.clearance_mm = 0.01  # type: ignore[misc]
    assert isinstance(spec, TaskSpec)


def test_tasks_resolve_by_full_or_short_id_or_all():
    assert resolve_tasks("all") == list(registered_ids())
    assert resolve_tasks("USBC-v1,InsertBench/Plug-v1") == ["InsertBench/USBC-v1", "InsertBench/Plug-v1"]
    # Without a version, as the checkpoints are named: the registered (latest) version.
    assert resolve_tasks("MetalPart-0.03mm,InsertBench/USBC") == ["InsertBench/MetalPart-0.03mm-v1",
                                                                  "InsertBench/USBC-v1"]
    with pytest.raises(SystemExit, match="unknown task 'MetalPart-0.03'"):
        resolve_tasks("MetalPart-0.03")
    # Registered, but a family: no clearance to run it at.
    for name in ("MetalPart-v1", "MetalPart"):
        with pytest.raises(SystemExit, match=f"task '{name}' needs clearance_mm="):
            resolve_tasks(name)
