"""Drawing a Bezier-smoothed path in the style of the paper's Fig. 11: the path before smoothing blue, the
smoothed path red with its fitted curves black, start a red circle and target a green star.

Off-screen only (Agg canvas, matplotlib imported inside the functions), like :mod:`ibjps.viz.maps`.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ibjps.path.metrics import path_length
from ibjps.viz import style
from ibjps.viz.maps import draw_map, new_figure

__all__ = ["draw_smoothing", "save_smoothing_png"]


def _ends(result, smooth_path):
    w = np.asarray(smooth_path.waypoints)
    start = getattr(result, "start", None) if result is not None else None
    goal = getattr(result, "goal", None) if result is not None else None
    if start is None or goal is None or len(w) == 0:
        start, goal = tuple(w[0]), tuple(w[-1])
    return start, goal


def _draw_before(ax, smooth_path, label=True):
    w = np.asarray(smooth_path.waypoints, dtype=float)
    ax.plot(w[:, 0], w[:, 1], color=style.SMOOTH_BEFORE, linewidth=style.SMOOTH_BEFORE_WIDTH, zorder=3,
            label="before smoothing" if label else None)


def _draw_after(ax, smooth_path):
    xy = np.asarray(smooth_path.cells_xy)
    on = np.asarray(smooth_path.on_curve)
    ax.plot(xy[:, 0], xy[:, 1], color=style.SMOOTH_AFTER, linewidth=style.PATH_WIDTH, zorder=4,
            label="smoothed path")
    # the curve parts: runs of consecutive on-curve points, drawn on top in black
    curve = np.ma.masked_array(xy, mask=np.repeat(~on[:, None], 2, axis=1))
    ax.plot(curve[:, 0], curve[:, 1], color=style.SMOOTH_CURVE, linewidth=style.PATH_WIDTH, zorder=4.5,
            label=f"Bezier curves ({smooth_path.corners_smoothed})")


def draw_smoothing(grid, result, smooth_path, ax=None, before: bool = True, after: bool = True, title=None):
    """Draw the map with the path before smoothing (blue, ``before``) and the smoothed path (red, curves
    black, ``after``) on ``ax`` (a new off-screen figure if ``None``); returns the axes. ``result`` (a
    PlanResult or ``None``) only supplies start and goal; the paths come from ``smooth_path``."""
    start, goal = _ends(result, smooth_path)
    if title is None:
        title = (f"{smooth_path.corners_smoothed} corners smoothed, {smooth_path.corners_kept} kept sharp, "
                 f"length {smooth_path.length_m:.2f} m")
    ax = draw_map(grid, ax=ax, start=start, goal=goal, title=title)
    if before:
        _draw_before(ax, smooth_path)
    if after:
        _draw_after(ax, smooth_path)
    ax.legend(loc="lower right", fontsize=style.LABEL_FONT_SIZE - 1, framealpha=0.85)
    return ax


def save_smoothing_png(grid, result, smooth_path, path: str | os.PathLike, dpi: int = style.DPI) -> Path:
    """Two panels like Fig. 11: (a) the path before smoothing (blue), (b) after (red, curves black).
    Writes the PNG ``path`` and returns it."""
    path = Path(path)
    fig = new_figure(grid)
    w, h = fig.get_size_inches()
    fig.set_size_inches(2 * w, h)
    ax1, ax2 = fig.subplots(1, 2)
    length_before = path_length(smooth_path.waypoints) * grid.resolution
    turns = smooth_path.corners_smoothed + smooth_path.corners_kept
    draw_smoothing(grid, result, smooth_path, ax=ax1, after=False,
                   title=f"(a) before: {turns} turning points, {length_before:.2f} m")
    draw_smoothing(grid, result, smooth_path, ax=ax2, before=False,
                   title=f"(b) after: {smooth_path.corners_smoothed} curves, {smooth_path.length_m:.2f} m")
    fig.tight_layout()
    fig.savefig(path, dpi=dpi, format="png")
    return path
