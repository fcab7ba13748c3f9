"""benchmarks/seam_contacts.py --traces: a point found by two geom pairs counts as coincident,
two points apart do not, and the force share is the coincident points' share."""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from seam_contacts import coincident_stats  # noqa: E402


def _contact(p, n, f, geoms):
    return {"p_mm": p, "n": n, "f_n": f, "pen_um": 0.0, "geoms": geoms}


def test_coincident_contacts_are_counted_from_a_trace(tmp_path):
    edge = [6.015, 0.0, -0.8]
    rows = [
        {"task": "InsertBench/MetalPart-0.03mm-v1"},  # the header row has no contacts
        {"step": 1, "contacts": []},  # not in contact
        {"step": 2, "contacts": [  # one point found by the wall and the chamfer box, one apart
            _contact(edge, [0.924, 0, -0.383], 3.0, ["part_tip_+1x", "target_wall_+x"]),
            _contact(edge, [0.924, 0, -0.383], 3.0, ["part_tip_+1x", "target_chamfer_+x"]),
            _contact([-6.015, 0.0, -5.0], [-1, 0, 0], 4.0, ["part_x", "target_wall_-x"])]},
        {"step": 3, "contacts": [  # same point, different normals: two contacts, not one twice
            _contact(edge, [1, 0, 0], 1.0, ["part_x", "target_wall_+x"]),
            _contact(edge, [0.707, 0, -0.707], 1.0, ["part_x", "target_chamfer_+x"])]},
    ]
    path = tmp_path / "trace.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    s = coincident_stats(str(path))
    assert (s["steps_in_contact"], s["with_coincident"], s["max_multiplicity"]) == (2, 1, 2)
    assert s["coincident_force_share"] == pytest.approx(6.0 / 12.0)
    assert dict(s["top_pairs"]) == {("part_tip_+1x", "target_wall_+x"): 1, ("part_tip_+1x", "target_chamfer_+x"): 1}
