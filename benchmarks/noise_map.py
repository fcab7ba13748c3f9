"""The noise map (issue 19, item 11): success of the non-privileged ``pose-servo`` reference
over ``pose_noise_scale`` x clearance on MetalPart (v1), with Wilson 95 % intervals and
failure classes, as a table and a figure.

    python benchmarks/noise_map.py --out noise_map.jsonl            # 5 x 4 cells x 30 episodes
    python benchmarks/noise_map.py --out noise_map.jsonl --resume   # continue it after a kill
    python benchmarks/noise_map.py --quick --workers 1              # smoke run: 2 cells x 2 episodes
    python benchmarks/noise_map.py --out noise_map.jsonl --reference leaderboard/results/pose-servo.json

``pose_noise_scale=k`` multiplies the estimator's error only (docs/perception.md: k = 0 is
the true poses; calibration, repeatability and depth noise stay). The evaluation harness
(insertbench.harness.runner) runs registered ids with their registered kwargs and passes
no env kwargs, so each cell makes ``InsertBench/MetalPart-<c>mm-v1`` with
``pose_noise_scale=k`` itself and runs the harness's episode loop on its public ``id``
seeds (benchmarks/map_cells.py): every cell sees the same episodes, and the policy is told
the registered id, as in an evaluation. So a k = 1 cell is the first episodes of
``insertbench eval --policy pose-servo`` on its task's ``id`` split; ``--reference`` takes
them from that evaluation's results file (or its episode log while it runs) instead of
running them again, where the file's task record equals this code's env
(map_cells.results_cells). Cells that a still-running evaluation has not finished yet (with
``--out``) run last: the other cells first, then the file is read again.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from map_cells import Cell, add_arguments, floats, results_cells, run_cell, run_cells, run_map, summary

from insertbench.harness.reference import pose_servo
from insertbench.sim.compliance import DEFAULT_MODE, MODES
from insertbench.tasks import METAL_PART_CLEARANCES_MM

SCALES = (0.0, 0.25, 0.5, 1.0, 2.0)
FIGURE = Path(__file__).resolve().parents[1] / "docs" / "figures" / "noise_map.png"


def grid(scales, clearances, compliance: str, episodes: int, split: str) -> list[Cell]:
    cells = []
    for c in clearances:
        env_id = f"InsertBench/MetalPart-{c:g}mm-v1"
        for k in scales:
            cells.append(Cell({"clearance_mm": c, "pose_noise_scale": k, "compliance": compliance}, env_id,
                              {"pose_noise_scale": k, "compliance": compliance}, split=split, episodes=episodes))
    return cells


def _pose_servo_cell(cell: Cell) -> dict:
    return run_cell(cell, pose_servo)


def plot(results: list[dict], path: Path, title: str) -> None:
    """Success (Wilson 95 %) against the noise scale, one line per clearance (each line
    shifted by up to 2 % of the axis, so that equal rates do not hide each other)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    clearances = list(dict.fromkeys(r["params"]["clearance_mm"] for r in results))
    span = max(r["params"]["pose_noise_scale"] for r in results) or 1.0
    for j, c in enumerate(clearances):
        pts = sorted((r["params"]["pose_noise_scale"], summary(r)) for r in results
                     if r["params"]["clearance_mm"] == c)
        dodge = (j - (len(clearances) - 1) / 2) * 0.01 * span  # keeps equal rates' bars apart
        x = [k + dodge for k, _ in pts]
        y = [s["rate"] for _, s in pts]
        err = [[s["rate"] - s["ci95"][0] for _, s in pts], [s["ci95"][1] - s["rate"] for _, s in pts]]
        ax.errorbar(x, y, yerr=err, marker="o", ms=4, capsize=3, label=f"{c:g} mm")
    ax.set_xlabel("pose_noise_scale (estimator error x k)")
    ax.set_ylabel("success")
    ax.set_ylim(-0.05, 1.05)
    ax.legend(title="clearance", fontsize=8)
    ax.set_title(title, fontsize=8, wrap=True)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scales", type=floats, default=list(SCALES), help="pose_noise_scale values")
    parser.add_argument("--clearances", type=floats, default=list(METAL_PART_CLEARANCES_MM),
                        help=f"mm, of the registered tiers {METAL_PART_CLEARANCES_MM}")
    parser.add_argument("--compliance", default=DEFAULT_MODE, choices=sorted(MODES))
    parser.add_argument("--reference", type=Path, default=None,
                        help="an `insertbench eval --policy pose-servo` results file (or a running one's --out): "
                             "its first episodes of each task's id split are the k = 1 cells")
    add_arguments(parser, 30, FIGURE, "0.08 mm, scales 0 and 1, 2 episodes")
    args = parser.parse_args()
    if args.quick:
        args.scales, args.clearances, args.episodes = [0.0, 1.0], [0.08], min(args.episodes, 2)
    bad = [c for c in args.clearances if c not in METAL_PART_CLEARANCES_MM]
    if bad:  # pose-servo reads the seat depth from the registered id it is told
        parser.error(f"clearances {bad} are not registered tiers {METAL_PART_CLEARANCES_MM}")
    if any(k < 0 for k in args.scales):
        parser.error(f"pose_noise_scale must be >= 0, got {args.scales}")

    cells = grid(args.scales, args.clearances, args.compliance, args.episodes, args.split)
    given, awaited = None, []
    if args.reference is not None:
        given = results_cells(cells, args.reference, "pose-servo", awaited if args.out else None)
    if awaited:  # the others first, then what the evaluation has finished by then is taken
        print(f"{len(awaited)} cells wait for {args.reference} to finish them: the other cells run first",
              file=sys.stderr, flush=True)
        run_cells([c for c in cells if c not in awaited], _pose_servo_cell, args.workers, args.out, args.resume,
                  given)
        given = results_cells(cells, args.reference, "pose-servo")
        args.resume = True  # the first pass is in --out now
    run_map(args, cells, _pose_servo_cell, ["clearance_mm", "pose_noise_scale"], plot, FIGURE,
            f"pose-servo on MetalPart-v1 ({args.compliance})", given)


if __name__ == "__main__":
    main()
