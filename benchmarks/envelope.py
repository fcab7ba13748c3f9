"""The aim-error envelope (issue 19, item 11): success and failure classes of the privileged
scripted expert given a constant aim error, per compliance mode, clearance (MetalPart-v1),
lateral offset and tilt about each of the part's two axes, with Whitney's wedging bound
beside; then (item 8) a learned policy's success with streaming and with step-and-settle
execution, if a checkpoint is given.

    python benchmarks/envelope.py --out envelope.jsonl          # the full grid (hours)
    python benchmarks/envelope.py --out envelope.jsonl --resume # continue it after a kill
    python benchmarks/envelope.py --out envelope.jsonl --stop-at-zero  # each curve ends at its first 0/16
    python benchmarks/envelope.py --ablation --clearances 0.08 --out ablation.jsonl  # v0 -> v1, one change each
    python benchmarks/envelope.py --quick --workers 1           # smoke run: 3 cells x 2 episodes
    python benchmarks/envelope.py --checkpoint ckpt.pt --policy posedp   # + stream vs settle

The aim error is a wrong belief: the expert (insertbench.expert, its logic unchanged) is
handed the true ``info`` with the target's pose shifted in the entry plane by the lateral
offset and the part's pose turned about its tip by the inverse of the tilt (about the
part's x or y axis). It steers the believed part onto the believed hole, so the true part
arrives off by the offset and tilted by the tilt, and descends along the hole's true axis;
its integral corrections cancel the arm's errors, not this one. Axes: x is the part's long
side (12 mm), y the jaw axis (8 mm); a tilt about x turns the part across its 8 mm side
(the pads hold it stiffly), about y across its 12 mm side, the pads' pivot axis.

Whitney's wedging condition (D. E. Whitney, "Quasi-static assembly of compliantly
supported rigid parts", J. Dyn. Sys., Meas., Control 104(1), 1982): a peg entering at a
tilt theta below c / mu cannot wedge, c = (D - d) / D the clearance ratio (D the hole's,
d the part's width across the plane of the tilt) and mu the part-bore friction
(TaskSpec.friction). Drawn as a vertical line per axis.

Cells run the harness's episode loop on the public ``id`` seeds (benchmarks/map_cells.py):
every cell sees the same episodes. Wilson 95 % intervals: insertbench.harness.summary.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math
import textwrap
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from compliance import ablation_tables
from map_cells import Cell, add_arguments, floats, run_cell, run_map, summary

from insertbench import se3
from insertbench.expert import ExpertConfig, Percept, ScriptedExpert
from insertbench.harness.reference import ScriptedPolicy
from insertbench.sim.compliance import MODES
from insertbench.tasks import METAL_PART_CLEARANCES_MM, metal_part

ENV_ID = "InsertBench/MetalPart-v1"
AXES = ("x", "y")
FIGURE = Path(__file__).resolve().parents[1] / "docs" / "figures" / "envelope.png"
# compliance.py's one-change-at-a-time tables between v0's and v1's, less those equal to a
# registered mode (aloha, rcc, stiff: run as modes), by name: --ablation runs these.
ABLATION = {t.name: t for t in ablation_tables()
            if not any(dataclasses.replace(m, name=t.name) == t for m in MODES.values())}


@dataclass(frozen=True)
class AimError:
    """A constant aim error: lateral offset ``lateral_mm`` in the entry plane at
    ``lateral_dir_deg`` from the target's x axis, and a tilt ``tilt_deg`` about the part's
    ``tilt_axis`` (x or y; the target's, with which the aligned part's agree)."""

    lateral_mm: float = 0.0
    lateral_dir_deg: float = 0.0
    tilt_deg: float = 0.0
    tilt_axis: str = "x"

    def __post_init__(self):
        if self.tilt_axis not in AXES:
            raise ValueError(f"tilt_axis must be one of {AXES}, got {self.tilt_axis!r}")
        if not all(math.isfinite(v) for v in (self.lateral_mm, self.lateral_dir_deg, self.tilt_deg)):
            raise ValueError(f"aim error must be finite, got {self}")

    def believed_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, B): the expert is told the target at T_b^t · A and the part at T_b^s · B.
        A = the lateral offset in the entry plane (a translation: the believed hole axis is
        parallel to the true one); B = the tilt's inverse about the part's tip, in the
        part's frame. The expert puts the believed part at a pose X over the believed hole,
        so the true part sits at A · X · B^-1: off by the lateral offset, tilted by the tilt
        about its own axis, descending along the hole's true axis, as Whitney's peg."""
        phi = np.deg2rad(self.lateral_dir_deg)
        offset = self.lateral_mm * 1e-3 * np.array([np.cos(phi), np.sin(phi), 0.0])
        tilt = np.deg2rad(self.tilt_deg) * np.eye(3)[AXES.index(self.tilt_axis)]
        return se3.make_pose(np.eye(3), offset), se3.make_pose(se3.exp_so3(-tilt), np.zeros(3))


class AimErrorExpert(ScriptedExpert):
    """The scripted expert acting on ``info`` with the target and part poses replaced by
    the beliefs (``AimError.believed_poses``); the depth stays the true one."""

    def __init__(self, control_hz: float, error: AimError, config: ExpertConfig = ExpertConfig()):
        self._A, self._B = error.believed_poses()
        super().__init__(control_hz, config)

    def act(self, info: dict) -> np.ndarray:
        truth = Percept.from_info(info)
        return self.act_on(dataclasses.replace(truth, T_base_target=truth.T_base_target @ self._A,
                                               T_base_source=truth.T_base_source @ self._B))


class AimErrorPolicy(ScriptedPolicy):
    """``scripted`` behind the policy protocol, with the aim error."""

    def __init__(self, error: AimError):
        super().__init__()
        self.error = error

    def reset(self, task_info) -> None:
        self._expert = AimErrorExpert(task_info.control_hz, self.error, self.config)


def whitney_wedging_deg(clearance_mm: float, tilt_axis: str) -> float:
    """theta < c / mu (degrees) for a tilt about ``tilt_axis`` of MetalPart at ``clearance_mm``:
    c = (D - d) / D across the plane of the tilt (about x: the y widths)."""
    spec = metal_part(clearance_mm)
    part, hole = ((spec.part_y_mm, spec.hole_y_mm) if tilt_axis == "x" else (spec.part_x_mm, spec.hole_x_mm))
    return math.degrees((hole - part) / hole / spec.friction)


def grid(modes, clearances, laterals, tilts, axes, sweep: str, lateral_dir_deg: float, episodes: int,
         split: str) -> list[Cell]:
    """``product``: every lateral offset with every tilt about each axis; ``axes``: lateral
    offsets without tilt, and tilts without lateral offset. A zero tilt is one cell (axis
    "-"), shared by both axes' curves."""
    aims = set()
    for lat, tilt, axis in itertools.product(laterals, tilts, axes):
        if sweep == "axes" and lat and tilt:
            continue
        aims.add((lat, "-" if tilt == 0 else axis, tilt))
    cells = []
    for mode, c in itertools.product(modes, clearances):
        for lat, axis, tilt in sorted(aims):
            params = {"mode": mode, "clearance_mm": c, "lateral_mm": lat, "lateral_dir_deg": lateral_dir_deg,
                      "tilt_axis": axis, "tilt_deg": tilt}
            cells.append(Cell(params, ENV_ID, {"clearance_mm": c, "compliance": mode}, split=split,
                              episodes=episodes))
    return cells


def curves(cells: list[Cell]) -> list[list[Cell]]:
    """The ``axes`` grid's cells as the figure's curves, each from zero error outwards: per
    mode and clearance, the untilted lateral offsets, and the tilts about each axis."""
    groups: dict[tuple, list[Cell]] = {}
    for cell in cells:
        groups.setdefault((cell.params["mode"], cell.params["clearance_mm"]), []).append(cell)
    chains = []
    for group in groups.values():
        zero = [c for c in group if c.params["lateral_mm"] == 0 and c.params["tilt_deg"] == 0]
        chains.append(sorted((c for c in group if c.params["tilt_deg"] == 0), key=lambda c: c.params["lateral_mm"]))
        for axis in sorted({c.params["tilt_axis"] for c in group} - {"-"}):
            tilts = [c for c in group if c.params["tilt_axis"] == axis and c.params["lateral_mm"] == 0]
            chains.append(zero + sorted(tilts, key=lambda c: c.params["tilt_deg"]))
    return chains


def _aim_cell(cell: Cell) -> dict:
    p = cell.params
    error = AimError(p["lateral_mm"], p["lateral_dir_deg"], p["tilt_deg"], "x" if p["tilt_axis"] == "-" else
                     p["tilt_axis"])
    mode = cell.env_kwargs["compliance"]
    kwargs = None if mode in MODES else {**cell.env_kwargs, "compliance": ABLATION[mode]}
    return run_cell(cell, lambda: AimErrorPolicy(error), kwargs)


def lateral_capture_mm(clearance_mm: float) -> float:
    """The largest lateral offset at which the part's tip still lands on the hole's chamfer
    (so that the chamfer can guide it in): the chamfer's width plus the per-side gap."""
    spec = metal_part(clearance_mm)
    return spec.chamfer_mm + spec.gap_mm


def plot(results: list[dict], path: Path, title: str) -> None:
    """Two rows per compliance mode, one column per clearance. Top: success (Wilson 95 %)
    against tilt, one colour per lateral offset run with tilts (``--sweep product``; shifted
    by a few %, so that equal rates do not hide each other), solid about x and dashed about
    y, Whitney's bound per axis. Bottom:
    success against the lateral offset of the untilted cells, the chamfer's capture width
    beside."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    modes = list(dict.fromkeys(r["params"]["mode"] for r in results))
    clearances = list(dict.fromkeys(r["params"]["clearance_mm"] for r in results))
    laterals = sorted({r["params"]["lateral_mm"] for r in results})
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(laterals)))
    styles = {"x": "-", "y": "--"}
    size = (max(6.4, 3.4 * len(clearances)), 4.8 * len(modes))
    # Constrained layout leaves the suptitle its room (tight_layout let it cover the first title).
    fig, axs = plt.subplots(2 * len(modes), len(clearances), figsize=size, squeeze=False, sharey=True,
                            layout="constrained")
    for (i, mode), (j, c) in itertools.product(enumerate(modes), enumerate(clearances)):
        here = [r for r in results if r["params"]["mode"] == mode and r["params"]["clearance_mm"] == c]
        _plot_tilts(axs[2 * i][j], here, c, laterals, colours, styles)
        _plot_laterals(axs[2 * i + 1][j], here, c)
        axs[2 * i][j].set_title(f"{mode}, {c:g} mm", fontsize=9)
        if j == 0:
            axs[2 * i][j].set_ylabel("success")
            axs[2 * i + 1][j].set_ylabel("success (no tilt)")
    axs[0][0].legend(fontsize=6, title="lateral, tilt axis; black: Whitney c/mu", title_fontsize=6)
    axs[1][0].legend(fontsize=6)
    fig.suptitle(textwrap.fill(title, 100), fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _error_bars(summaries: list[dict]) -> list[list[float]]:
    return [[s["rate"] - s["ci95"][0] for s in summaries], [s["ci95"][1] - s["rate"] for s in summaries]]


def _plot_tilts(ax, here: list[dict], c: float, laterals: list[float], colours, styles: dict) -> None:
    for n, (lat, colour) in enumerate(zip(laterals, colours)):
        dodge = (n - (len(laterals) - 1) / 2) * 0.02  # keeps equal rates' bars apart
        row = [r for r in here if r["params"]["lateral_mm"] == lat]
        tilted = {r["params"]["tilt_axis"] for r in row} - {"-"}
        if lat and not tilted:
            continue  # an offset run without tilt only: the lateral panel has it
        for axis in sorted(tilted) or ["-"]:  # untilted cells alone: one marker
            pts = sorted((r["params"]["tilt_deg"], summary(r)) for r in row if r["params"]["tilt_axis"] in ("-", axis))
            x = [t * (1 + dodge) if t else dodge * 0.1 for t, _ in pts]
            label = f"{lat:g} mm" + (f", about {axis}" if axis != "-" else "")
            ax.errorbar(x, [s["rate"] for _, s in pts], yerr=_error_bars([s for _, s in pts]), color=colour,
                        linestyle=styles.get(axis, "-"), marker="o", ms=3, capsize=2, label=label)
    for axis in AXES:
        ax.axvline(whitney_wedging_deg(c, axis), color="k", linestyle=styles[axis], linewidth=0.8, alpha=0.6)
    ax.set_ylim(-0.05, 1.05)
    ax.set_xscale("symlog", linthresh=0.1)  # tilts from 0.1 deg (Whitney at 0.01 mm) to degrees
    right = max([r["params"]["tilt_deg"] for r in here] + [whitney_wedging_deg(c, a) for a in AXES])
    ax.set_xlim(-0.02, 1.3 * right)
    ax.set_xlabel("aim tilt (deg)", fontsize=8)


def _plot_laterals(ax, here: list[dict], c: float) -> None:
    pts = sorted((r["params"]["lateral_mm"], summary(r)) for r in here if r["params"]["tilt_deg"] == 0)
    ax.errorbar([lat for lat, _ in pts], [s["rate"] for _, s in pts], yerr=_error_bars([s for _, s in pts]),
                color="C0", marker="o", ms=3, capsize=2, label="no tilt")
    ax.axvline(lateral_capture_mm(c), color="k", linestyle=":", linewidth=0.8, alpha=0.6,
               label="chamfer + per-side gap")
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel("aim lateral offset (mm)", fontsize=8)


def execution_comparison(args) -> None:
    """Item 8: a learned policy on the registered MetalPart tiers (default compliance), with
    execution="stream" and "settle", through the evaluation harness."""
    if args.checkpoint is None:
        print("\nexecution stream vs settle (issue 19 item 8): skipped, no --checkpoint given "
              "(it needs a trained PoseDP or SPOT-style checkpoint)")
        return
    from insertbench.harness.runner import EvalConfig, evaluate
    from insertbench.harness.summary import summarise

    tasks = [f"InsertBench/MetalPart-{c:g}mm-v1" for c in args.clearances if c in METAL_PART_CLEARANCES_MM]
    if not tasks:
        raise SystemExit(f"the execution comparison runs on registered tiers {METAL_PART_CLEARANCES_MM}: "
                         f"none in --clearances {args.clearances}")
    print(f"\nexecution stream vs settle: {args.policy} {args.checkpoint}, {args.episodes} {args.split} "
          "episodes per task")
    for execution in ("stream", "settle"):
        t0 = time.perf_counter()
        doc = evaluate(EvalConfig(policy=args.policy, checkpoint=args.checkpoint,
                                  policy_kwargs={"execution": execution}, tasks=tuple(tasks), splits=(args.split,),
                                  episodes=args.episodes, workers=args.workers, progress=False))
        for row in summarise(doc["episodes"], tasks, [args.split]):
            lo, hi = row["ci95"]
            fails = ", ".join(f"{k} {v}" for k, v in row["failures"].items()) or "-"
            print(f"{execution:<7} {row['env_id']:<32} {row['successes']:>3}/{row['episodes']:<3} "
                  f"{row['success_rate']:5.2f} [{lo:.2f}, {hi:.2f}]  {fails}")
        print(f"{execution}: {time.perf_counter() - t0:.0f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--modes", default=",".join(MODES), help="compliance modes")
    parser.add_argument("--clearances", type=floats, default=list(METAL_PART_CLEARANCES_MM), help="mm, total")
    parser.add_argument("--lateral-mm", type=floats, default=[0.0, 0.1, 0.25, 0.5, 1.0])
    parser.add_argument("--lateral-dir-deg", type=float, default=0.0, help="direction of the offset from x")
    parser.add_argument("--tilt-deg", type=floats, default=[0.0, 0.1, 0.25, 0.5, 1.0, 2.0])
    parser.add_argument("--axes", default="x,y", help="tilt axes of the part")
    parser.add_argument("--sweep", choices=("axes", "product"), default="axes",
                        help="each error alone (the others zero), or every lateral x tilt (about 4x the cells)")
    parser.add_argument("--ablation", action="store_true",
                        help=f"instead of --modes, compliance.py's one-change tables between v0 and v1 that no "
                             f"mode equals: {'; '.join(ABLATION)}")
    parser.add_argument("--stop-at-zero", action="store_true",
                        help="stop each curve (the lateral offsets; the tilts about one axis) after its first cell "
                             "with no success: its larger errors are not run (``axes`` sweep only)")
    add_arguments(parser, 16, FIGURE, "aloha, 0.08 mm, no error / 0.5 mm / 1 deg about x, 2 episodes")
    parser.add_argument("--checkpoint", default=None, help="learned policy for the stream vs settle comparison")
    parser.add_argument("--policy", default="posedp", help="its entry point (posedp or spot)")
    args = parser.parse_args()
    if args.quick:
        args.modes, args.clearances, args.lateral_mm, args.tilt_deg, args.axes = "aloha", [0.08], [0.0, 0.5], \
            [0.0, 1.0], "x"
        args.sweep, args.episodes = "axes", min(args.episodes, 2)
    modes, axes = (list(ABLATION) if args.ablation else args.modes.split(",")), args.axes.split(",")
    bad = [m for m in modes if m not in MODES and m not in ABLATION] + [a for a in axes if a not in AXES]
    if bad:
        parser.error(f"unknown modes or axes {bad}: modes {sorted(MODES)}, axes {AXES}")
    if args.stop_at_zero and args.sweep != "axes":
        parser.error("--stop-at-zero follows the axes sweep's curves; --sweep product has none")

    print("Whitney's wedging bound theta < c/mu (deg), MetalPart, mu = "
          f"{metal_part(args.clearances[0]).friction:g}")
    for c in args.clearances:
        print(f"  {c:g} mm: about x {whitney_wedging_deg(c, 'x'):.3f}, about y {whitney_wedging_deg(c, 'y'):.3f}")
    cells = grid(modes, args.clearances, args.lateral_mm, args.tilt_deg, axes, args.sweep, args.lateral_dir_deg,
                 args.episodes, args.split)
    run_map(args, cells, _aim_cell, ["mode", "clearance_mm", "lateral_mm", "tilt_axis", "tilt_deg"], plot, FIGURE,
            "scripted expert with a constant aim error, MetalPart-v1",
            chains=curves(cells) if args.stop_at_zero else None)
    execution_comparison(args)


if __name__ == "__main__":
    main()
