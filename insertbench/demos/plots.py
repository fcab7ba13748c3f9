"""Figures of a demonstration set, after the paper's data figures (its Figs. 2, 8 and 9):
the source's position in the target frame (mm) over each demo, observed beside true, and
the post-insertion positions. Needs matplotlib (the ``plot`` extra); no pyplot, no display.
"""

from __future__ import annotations

import numpy as np

from insertbench.demos.demo import Demo

_SEARCH = ("retract", "backoff")


def _figure(size):
    from matplotlib.figure import Figure
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3d projection)

    return Figure(figsize=size, layout="constrained")


def _colours(n: int):
    from matplotlib import colormaps

    cmap = colormaps["tab10" if n <= 10 else "viridis"]
    return [cmap(i if n <= 10 else i / max(n - 1, 1)) for i in range(n)]


def trajectories_figure(demos: list[Demo], title: str = ""):
    """Left: 3D path of the source origin in the target frame per demo (observed solid, true
    dashed). Right: its height over the entry plane against time, searches marked."""
    fig = _figure((13, 5.5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    axz = fig.add_subplot(1, 2, 2)
    for d, c in zip(demos, _colours(len(demos))):
        obs, true = d.observations["rel_pose"][:, :3] * 1e3, d.rel_pose_true[:, :3] * 1e3
        ax3.plot(*obs.T, color=c, lw=0.9, label=f"seed {d.seed}")
        ax3.plot(*true.T, color=c, lw=0.7, ls="--")
        t = d.info["sim_time_s"]
        axz.plot(t, obs[:, 2], color=c, lw=0.9)
        axz.plot(t, true[:, 2], color=c, lw=0.7, ls="--")
        search = np.flatnonzero(np.isin(d.phase, _SEARCH)) + 1  # states reached by a search action
        axz.plot(t[search], true[search, 2], "x", color=c, ms=3)
    ax3.set(xlabel="x (mm)", ylabel="y (mm)", zlabel="z (mm)", title="source in target frame: observed —, true --")
    ax3.legend(fontsize=7, loc="upper left")
    axz.set(xlabel="time (s)", ylabel="z: height of the tip over the entry (mm)",
            title="height over time (x: search steps)")
    axz.axhline(0.0, color="k", lw=0.5)
    axz.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


def post_insertion_figure(demos: list[Demo], success_depth_mm: float, title: str = ""):
    """Scatter of the source origin in the target frame (mm) over the post-insertion states
    (true depth >= ``success_depth_mm``): observed (filled) and true (hollow); x-y and x-z."""
    fig = _figure((11, 5))
    axy, axz = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for d, c in zip(demos, _colours(len(demos))):
        seated = d.info["insertion_depth_mm"] >= success_depth_mm
        if not seated.any():
            continue
        obs, true = d.observations["rel_pose"][seated, :3] * 1e3, d.rel_pose_true[seated, :3] * 1e3
        for ax, (i, j) in ((axy, (0, 1)), (axz, (0, 2))):
            ax.scatter(obs[:, i], obs[:, j], s=6, color=c, label=f"seed {d.seed}")
            ax.scatter(true[:, i], true[:, j], s=14, facecolors="none", edgecolors=c, lw=0.6)
    axy.set(xlabel="x (mm)", ylabel="y (mm)", title="post-insertion position: observed ●, true ○")
    axz.set(xlabel="x (mm)", ylabel="z (mm)", title="post-insertion position (x-z)")
    for ax in (axy, axz):
        ax.grid(alpha=0.3)
        ax.set_aspect("equal", adjustable="datalim")
    axy.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    return fig
