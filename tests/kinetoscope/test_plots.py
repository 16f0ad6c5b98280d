"""Plots are tested on their pixels: drawn curves put ink where the data says."""

import imageio.v3 as iio
import numpy as np
import pytest

from kinematics.curves import Channel, Key
from kinematics.errors import ShapeError, UnknownNameError
from kinetoscope import plots


def _ink(path):
    img = iio.imread(path)[..., :3].astype(float)
    return (img.mean(axis=2) < 200).mean()


def test_plot_curves_draws_and_is_atomic(tmp_path):
    ch = Channel([Key(0.0, 0.0, "bezier"), Key(1.0, 1.2, "bezier"), Key(2.0, 0.3)])
    out = plots.plot_curves({"left_elbow.flexion": ch}, tmp_path / "c.png")
    assert out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.png"]  # no temporary left behind
    assert _ink(out) > 0.005


def test_plot_curves_changes_with_data(tmp_path):
    a = plots.plot_curves({"x": Channel([Key(0, 0.0), Key(1, 1.0)])}, tmp_path / "a.png")
    b = plots.plot_curves({"x": Channel([Key(0, 1.0), Key(1, 0.0)])}, tmp_path / "b.png")
    assert not np.array_equal(iio.imread(a), iio.imread(b))


def test_plot_curves_unknown_name(tmp_path):
    with pytest.raises(UnknownNameError, match="did you mean"):
        plots.plot_curves({"left_elbow.flexion": Channel([Key(0, 0.0), Key(1, 1.0)])},
                          tmp_path / "x.png", names=["left_elbow.flexon"])


def test_plot_velocity_and_pcurve(tmp_path):
    ch = Channel([Key(0, 0.0, "catmull_rom"), Key(1, 1.0, "catmull_rom"), Key(2, 0.0)])
    assert _ink(plots.plot_velocity({"y": ch}, tmp_path / "v.png")) > 0.005
    t = np.linspace(0, 1, 30)
    pos = np.stack([t, 0 * t, t ** 2], axis=1)
    assert _ink(plots.plot_pcurve(pos, tmp_path / "p.png", times=t)) > 0.005
    with pytest.raises(ShapeError):
        plots.plot_pcurve(pos[:, :2], tmp_path / "bad.png")
    assert not (tmp_path / "bad.png").exists()


def test_plot_compare_and_workspace(tmp_path):
    t = np.linspace(0, 1, 50)
    k = np.stack([np.sin(t), np.cos(t)], axis=1)
    s = k + 0.05
    out = plots.plot_compare(t, ["a.flexion", "b.flexion"], k, s, tmp_path / "cmp.png")
    assert _ink(out) > 0.005
    with pytest.raises(ShapeError):
        plots.plot_compare(t, ["a.flexion"], k, s, tmp_path / "bad.png")
    pts = np.random.default_rng(0).uniform(-1, 1, (100, 3))
    assert _ink(plots.plot_workspace(pts, pts[:, 0] > 0, tmp_path / "ws.png")) > 0.005
