"""benchmarks/envelope.py: the grid's curves, along which --stop-at-zero stops."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from envelope import curves, grid  # noqa: E402


def test_curves_run_from_zero_error_outwards_and_cover_the_grid():
    cells = grid(["aloha", "rcc"], [0.28, 0.01], [0.0, 0.1, 0.5], [0.0, 0.25, 1.0], ["x", "y"], "axes", 0.0, 16, "id")
    chains = curves(cells)
    assert len(chains) == 2 * 2 * 3  # per mode and clearance: the lateral offsets, the tilts about x and y
    assert {c.key() for chain in chains for c in chain} == {c.key() for c in cells}
    for chain in chains:
        p = [c.params for c in chain]
        assert p[0]["lateral_mm"] == 0 and p[0]["tilt_deg"] == 0  # every curve starts at zero error
        assert len({(q["mode"], q["clearance_mm"]) for q in p}) == 1
        if any(q["tilt_deg"] for q in p):
            assert [q["tilt_deg"] for q in p] == [0.0, 0.25, 1.0] and {q["lateral_mm"] for q in p} == {0.0}
            assert len({q["tilt_axis"] for q in p[1:]}) == 1
        else:
            assert [q["lateral_mm"] for q in p] == [0.0, 0.1, 0.5]


def test_the_ablation_runs_the_one_change_tables_that_no_mode_equals():
    import dataclasses

    from compliance import ablation_tables
    from envelope import ABLATION

    from insertbench.sim.compliance import MODES

    tables = ablation_tables()
    equal_to_a_mode = [t.name for t in tables if any(dataclasses.replace(m, name=t.name) == t for m in MODES.values())]
    assert len(equal_to_a_mode) == 3  # the aloha, rcc and stiff steps run as modes
    assert list(ABLATION) == [t.name for t in tables if t.name not in equal_to_a_mode]
    assert "v0 (Menagerie+module)" in ABLATION and not set(ABLATION) & set(MODES)
