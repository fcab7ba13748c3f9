"""The figures plot what the demos hold: the observed and true source positions in mm."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from insertbench.demos.plots import post_insertion_figure, trajectories_figure  # noqa: E402


def test_trajectories_show_observed_and_true_paths_in_mm(human_demos, tmp_path):
    demos = human_demos.demos
    fig = trajectories_figure(demos, "t")
    ax3, axz = fig.axes[:2]
    lines = ax3.get_lines()
    assert len(lines) == 2 * len(demos)
    for d, observed, true in zip(demos, lines[0::2], lines[1::2]):
        xs, ys, zs = observed.get_data_3d()
        assert np.allclose(np.c_[xs, ys, zs], d.observations["rel_pose"][:, :3] * 1e3)
        assert np.allclose(np.array(true.get_data_3d()).T, d.rel_pose_true[:, :3] * 1e3)
    t, z = axz.get_lines()[0].get_data()
    assert np.allclose(t, demos[0].info["sim_time_s"]) and np.allclose(z, demos[0].observations["rel_pose"][:, 2] * 1e3)
    fig.savefig(tmp_path / "t.png", dpi=50)
    from PIL import Image

    assert Image.open(tmp_path / "t.png").size == (13 * 50, int(5.5 * 50))


def test_post_insertion_scatter_holds_the_seated_states(human_demos):
    demos = human_demos.demos
    d_success = 0.9 * 15.0
    fig = post_insertion_figure(demos, d_success)
    axy = fig.axes[0]
    observed = axy.collections[0::2]
    assert len(observed) == len(demos)
    for d, pts in zip(demos, observed):
        seated = d.info["insertion_depth_mm"] >= d_success
        assert 15 <= seated.sum() < d.n_steps  # at least the 0.5 s success hold
        assert np.allclose(pts.get_offsets(), d.observations["rel_pose"][seated, :2] * 1e3)
