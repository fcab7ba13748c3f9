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
