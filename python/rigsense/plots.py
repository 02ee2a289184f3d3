"""rigsense.plots: the thesis's figures with matplotlib (files or Figure objects).

- :func:`trajectory_scatter` — the path walked, in the world frame, seen from above (thesis Fig. 25);
- :func:`joint_time_series` — one coordinate of a joint over time (thesis Fig. 26);
- :func:`time_pie` — pie chart of the time per category, zones or postures (thesis Fig. 24).

Every function returns the ``matplotlib.figure.Figure`` and, with ``path``, also saves it.
"""
from __future__ import annotations

import numpy as np

from .optional_imports import require as _require

# No backend is forced: a notebook keeps its inline one, and without a display matplotlib picks
# Agg by itself (forcing Agg here once hid every plot of a notebook that imported this module).
plt = _require("matplotlib.pyplot", "rigsense.plots")

__all__ = ["trajectory_scatter", "joint_time_series", "time_pie"]

_AXES = {"x": 0, "y": 1, "z": 2}


def _axis(name: str, argument: str) -> int:
    if name not in _AXES:
        raise ValueError(f"{argument}: must be 'x', 'y' or 'z', got {name!r}")
    return _AXES[name]


def _finish(fig, path):
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=100)
    return fig


def trajectory_scatter(points_in_world, horizontal=("x", "z"), colour_by=None, sensors=None, title="Trajectory",
                       path=None):
    """Scatter of a trajectory on the floor of the world frame (thesis Fig. 25).

    Parameters
    ----------
    points_in_world : (T, 3) metres (e.g. the head or the body centre per frame); NaN rows are skipped
    horizontal : the two world axes of the floor, ('x', 'z') for a y-up (Kinect) world
    colour_by : optional (T,) values (e.g. timestamps) for the marker colours
    sensors : optional {name: (3,) position} drawn as labelled triangles
    """
    points = np.asarray(points_in_world, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points_in_world: must be (T, 3), got shape {points.shape}")
    a, b = _axis(horizontal[0], "horizontal"), _axis(horizontal[1], "horizontal")
    keep = np.all(np.isfinite(points), axis=1)
    fig, ax = plt.subplots(figsize=(6, 5))
    colours = None if colour_by is None else np.asarray(colour_by, dtype=np.float64)[keep]
    artist = ax.scatter(points[keep, a], points[keep, b], c=colours, s=8, cmap="viridis")
    if colours is not None:
        fig.colorbar(artist, ax=ax)
    for name, position in (sensors or {}).items():
        p = np.asarray(position, dtype=np.float64)
        ax.plot(p[a], p[b], "k^", markersize=10)
        ax.annotate(name, (p[a], p[b]), textcoords="offset points", xytext=(5, 5))
    ax.set_xlabel(f"{horizontal[0]} (m)")
    ax.set_ylabel(f"{horizontal[1]} (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title)
    return _finish(fig, path)


def joint_time_series(timestamps_s, joint_positions, axis="x", joint_name="joint", gap_s=2.0, path=None):
    """One coordinate of one joint against time (thesis Fig. 26); gaps over ``gap_s`` break the line.

    Parameters
    ----------
    timestamps_s : (T,) seconds
    joint_positions : (T, 3) metres
    axis : 'x' | 'y' | 'z'
    """
    t = np.asarray(timestamps_s, dtype=np.float64).ravel()
    p = np.asarray(joint_positions, dtype=np.float64)
    if p.shape != (t.size, 3):
        raise ValueError(f"joint_positions: must be (T, 3) with T = {t.size}, got shape {p.shape}")
    k = _axis(axis, "axis")
    values = p[:, k].copy()
    times = t - (t[0] if t.size else 0.0)
    # NaN after a gap so that matplotlib does not join across it.
    if t.size > 1:
        gaps = np.flatnonzero(np.diff(t) > gap_s)
        times = np.insert(times, gaps + 1, np.nan)
        values = np.insert(values, gaps + 1, np.nan)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(times, values, ".-", markersize=3)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{joint_name} {axis} (m)")
    ax.set_title(f"{joint_name} {axis} over time")
    return _finish(fig, path)


def time_pie(seconds_per_category, title="Time per category", path=None):
    """Pie chart of time per category with percentages rounded as the thesis does (Fig. 24).

    Parameters
    ----------
    seconds_per_category : {category: seconds} (e.g. ``time_per_category(...)["seconds"]``)
    """
    items = [(str(k), float(v)) for k, v in dict(seconds_per_category).items()]
    if not items:
        raise ValueError("seconds_per_category: is empty")
    if any(not np.isfinite(v) or v < 0 for _, v in items):
        raise ValueError("seconds_per_category: values must be finite and >= 0")
    total = sum(v for _, v in items)
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    if total <= 0:
        ax.text(0.5, 0.5, "no time counted", ha="center", va="center")
        ax.axis("off")
    else:
        labels = [f"{k}\n{v:.1f} s" for k, v in items]
        ax.pie([v for _, v in items], labels=labels, autopct=lambda pct: f"{round(pct):d} %", startangle=90)
        ax.axis("equal")
    ax.set_title(title)
    return _finish(fig, path)
