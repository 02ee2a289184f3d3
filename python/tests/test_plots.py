"""rigsense.plots writes the thesis's figures (trajectory, time series, pie charts)."""
import numpy as np
import pytest

import rigsense.plots as plots


def test_figures_are_written(tmp_path):
    rng = np.random.default_rng(0)
    t = np.arange(200) / 12.0
    t[100:] += 5.0  # a gap the time series breaks at
    head = np.c_[np.sin(t), 1.6 + 0.01 * rng.normal(size=t.size), 2 + np.cos(t)]
    fig = plots.trajectory_scatter(head, colour_by=t, sensors={"kinect0": [0, 0, 0], "kinect1": [-2.26, 0, 0]},
                                   path=tmp_path / "trajectory.png")
    assert len(fig.axes[0].collections[0].get_offsets()) == 200
    fig = plots.joint_time_series(t, head, axis="x", joint_name="Head", path=tmp_path / "series.png")
    line = fig.axes[0].lines[0]
    assert np.isnan(line.get_xdata()).sum() == 1  # broken at the 5 s gap
    fig = plots.time_pie({"standing": 30.0, "sitting": 10.0}, path=tmp_path / "pie.png")
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert "75 %" in texts and "25 %" in texts
    for name in ("trajectory.png", "series.png", "pie.png"):
        assert (tmp_path / name).stat().st_size > 1000


def test_bad_input():
    with pytest.raises(ValueError, match="points_in_world"):
        plots.trajectory_scatter(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="axis"):
        plots.joint_time_series(np.arange(3.0), np.zeros((3, 3)), axis="w")
    with pytest.raises(ValueError, match="seconds_per_category"):
        plots.time_pie({})
    with pytest.raises(ValueError, match="seconds_per_category"):
        plots.time_pie({"a": -1.0})
