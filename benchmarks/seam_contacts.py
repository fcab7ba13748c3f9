"""Coincident contacts at seams (insertbench/checks/seams.py): how often an episode finds the
same contact point more than once, and whether that makes the contact stiffer.

Without ``--traces``: the seam probe on each MetalPart tier, a capsule of the part's edge
radius driven at each speed into a bore wall, into the wall-chamfer edge (both boxes find
it) and into that edge with the chamfer box off; per place the contact count, the deepest
contact of the impact and the static depth at rest.

With ``--traces``: the part-fixture contacts in ``benchmarks/jam_trace.py`` outputs, grouped
by point and normal: the share of control steps in contact that have a point found more
than once, the share of the normal force on such points, the largest multiplicity, and the
geom pairs that meet most often.

    python benchmarks/seam_contacts.py
    python benchmarks/jam_trace.py --policy pose-servo --task MetalPart-0.03mm-v1 --index 3 > trace.jsonl
    python benchmarks/seam_contacts.py --traces trace.jsonl
"""

from __future__ import annotations

import argparse
import collections
import json

from insertbench.checks.seams import PLACES, probe
from insertbench.tasks import make_spec


def probe_table(clearances: list[float], speeds: list[float], force_n: float) -> None:
    print(f"{'clearance':>9} {'speed':>6} {'place':>15} {'contacts':>8} {'impact depth':>13} {'static depth':>13}")
    for clearance in clearances:
        spec = make_spec("MetalPart", clearance)
        for speed in speeds:
            for place in PLACES:
                r = probe(spec, place, speed, force_n)
                print(f"{clearance:>6} mm {speed:>4} m/s {place:>15} {r.contacts:>8} {r.max_depth_m * 1e6:>10.4f} um"
                      f" {r.static_depth_m * 1e9:>10.3f} nm")


def coincident_stats(path: str) -> dict:
    """Coincident part-fixture contacts over the control steps of one jam_trace output."""
    in_contact = with_coincident = 0
    force = coincident_force = 0.0
    multiplicity, pairs = 1, collections.Counter()
    with open(path) as f:
        for line in f:
            contacts = json.loads(line).get("contacts")
            if not contacts:
                continue
            in_contact += 1
            groups = collections.defaultdict(list)
            for c in contacts:
                groups[(tuple(c["p_mm"]), tuple(c["n"]))].append(c)
                force += c["f_n"]
            repeated = [g for g in groups.values() if len(g) > 1]
            with_coincident += bool(repeated)
            for g in repeated:
                coincident_force += sum(c["f_n"] for c in g)
                multiplicity = max(multiplicity, len(g))
                pairs.update(tuple(sorted(c["geoms"])) for c in g)
    return {"steps_in_contact": in_contact, "with_coincident": with_coincident,
            "coincident_force_share": coincident_force / force if force else 0.0,
            "max_multiplicity": multiplicity, "top_pairs": pairs.most_common(4)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--clearances", default="0.28,0.08,0.03,0.01", help="MetalPart clearances (mm)")
    ap.add_argument("--speeds", default="0.01,0.1", help="impact speeds (m/s)")
    ap.add_argument("--force", type=float, default=10.0, help="the push after the impact (N)")
    ap.add_argument("--traces", nargs="+", help="jam_trace.py outputs to count coincident contacts in")
    args = ap.parse_args()
    if args.traces:
        for path in args.traces:
            s = coincident_stats(path)
            n = max(s["steps_in_contact"], 1)
            print(f"{path}: {s['with_coincident']} of {s['steps_in_contact']} control steps in contact "
                  f"({s['with_coincident'] / n:.0%}) have a point found more than once; "
                  f"{s['coincident_force_share']:.0%} of the normal force on such points; "
                  f"largest multiplicity {s['max_multiplicity']}")
            for pair, count in s["top_pairs"]:
                print(f"    {count:>5}  {pair[0]} / {pair[1]}")
        return
    probe_table([float(c) for c in args.clearances.split(",")], [float(v) for v in args.speeds.split(",")],
                args.force)


if __name__ == "__main__":
    main()
