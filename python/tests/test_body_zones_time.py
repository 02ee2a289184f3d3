"""Zones against matplotlib.path, time per category against a numpy re-statement of the rule."""
import numpy as np
import pytest
from matplotlib.path import Path

import rigsense.body as body


def test_polygon_zones_agree_with_matplotlib_path():
    rng = np.random.default_rng(4)
    polygon = np.array([[0, 0], [4, 0], [4, 2], [2, 2], [2, 4], [0, 4]], dtype=float)  # an L
    zones = body.ZoneMap()
    zones.add("living", polygon)
    points = rng.uniform(-1, 5, size=(3000, 3))
    names = np.array(zones.zone_names(points))
    inside = Path(polygon).contains_points(points[:, [0, 2]])  # floor (x, z) for y up
    assert np.array_equal(names == "living", inside)
    with pytest.raises(ValueError, match="polygon"):
        zones.add("line", np.array([[0.0, 0.0], [1.0, 1.0]]))


def test_thesis_midpoint_split():
    zones = body.ZoneMap.split_between("zone0", [0, 0, 0], "zone1", [-2.26, 0, 0])
    x = np.linspace(-4, 3, 50)
    points = np.c_[x, np.ones_like(x), np.full_like(x, 2.0)]
    names = np.array(zones.zone_names(points))
    assert np.array_equal(names == "zone0", x > -1.13)  # thesis: threshold = x of the second camera / 2


def _oracle(times, labels, gap):
    totals = {}
    for k in range(len(times) - 1):
        dt = times[k + 1] - times[k]
        totals.setdefault(labels[k], 0.0)
        if dt <= gap:
            totals[labels[k]] += dt
    totals.setdefault(labels[-1], 0.0)
    return totals


def test_time_per_category_matches_the_rule():
    rng = np.random.default_rng(5)
    steps = rng.choice([0.066, 0.1, 2.5, 0.5], size=400, p=[0.6, 0.3, 0.05, 0.05])
    times = np.cumsum(steps)
    labels = rng.choice(["standing", "sitting"], size=400)
    result = body.time_per_category(times, labels)
    expected = _oracle(times, list(labels), 2.0)
    assert result["seconds"].keys() == expected.keys()
    for k in expected:
        assert result["seconds"][k] == pytest.approx(expected[k], abs=1e-9)
    assert result["gaps_dropped"] == int(np.sum(steps[1:] > 2.0))
    backwards = body.time_per_category([0.0, 1.0, 0.5, 1.5], ["a"] * 4)
    assert backwards["out_of_order_frames"] == 1 and backwards["seconds"]["a"] == pytest.approx(1.5)
    with pytest.raises(ValueError, match="categories"):
        body.time_per_category([0.0, 1.0], ["a"])
