"""Drawing a planning result in the paper's style (Figs. 8-10): the map, the cells the search put on an
open list as grey squares, the path as a red line through the waypoints, start a red circle and target a
green star.

Like :mod:`ibjps.viz.maps`, matplotlib is imported inside the functions and only the off-screen Agg canvas
is used: no window is opened and pyplot's global state is left alone.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ibjps.viz import style
from ibjps.viz.maps import _cell_points, draw_map

__all__ = ["draw_plan", "plan_title", "save_plan_png"]


def _uses_jumps(result) -> bool:
    return result.options.get("policy", "jumps") == "jumps"


def plan_title(result) -> str:
    """The default figure title: the algorithm and the paper's Table 1 metrics."""
    searched = f"{result.jump_points} {'jump points' if _uses_jumps(result) else 'searched cells'}"
    if not result.found:
        return f"{result.algorithm}: no path ({searched})"
    return f"{result.algorithm}: length {result.length:.2f}, {searched}, {result.turning_points} turning points"


def _turns(wps: np.ndarray) -> np.ndarray:
    """The interior waypoints where the direction of travel changes (as in ``PlanResult.turning_points``)."""
    if len(wps) < 3:
        return wps[:0]
    seg = np.diff(wps, axis=0)
    a, b = seg[:-1], seg[1:]
    turn = (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] != 0) | ((a * b).sum(axis=1) <= 0)
    return wps[1:-1][turn]


def _open_mask(grid, cells) -> np.ndarray:
    """(H, W) bool mask of the cells in ``cells`` that lie on the map."""
    mask = np.zeros(grid.shape, dtype=bool)
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    if len(cells):
        ok = (cells[:, 0] >= 0) & (cells[:, 0] < grid.width) & (cells[:, 1] >= 0) & (cells[:, 1] < grid.height)
        mask[cells[ok, 1], cells[ok, 0]] = True
    return mask


def draw_plan(grid, result, ax=None, title=None, show_open=True, show_raw=False):
    """Draw ``result`` (a :class:`~ibjps.PlanResult` planned on ``grid``) and return the axes.

    * the map with start and target (:func:`~ibjps.viz.draw_map`);
    * ``show_open``: every cell that entered an open list (``result.open_cells``) as a grey square -- the
      jump points for the JPS family (the paper's grey squares), all generated cells for A*/Dijkstra (in a
      lighter grey, as in the paper's Fig. 13);
    * the path: a red line through the waypoints (cell centres), turning points as small dots;
    * ``show_raw``: the unpruned search path as a thin dashed line, when pruning changed it.

    ``title=None`` gives :func:`plan_title` (algorithm and metrics); ``title=""`` draws none.
    """
    from matplotlib.colors import ListedColormap

    ax = draw_map(grid, ax=ax, start=result.start, goal=result.goal,
                  title=plan_title(result) if title is None else (title or None))
    w, h = grid.width, grid.height
    extent = (-0.5, w - 0.5, h - 0.5, -0.5)
    if show_open and result.open_cells is not None and len(result.open_cells):
        mask = _open_mask(grid, result.open_cells)
        colour = style.JUMP_POINT if _uses_jumps(result) else style.EXPANDED
        # one transparent-or-grey image on top of the map: exact cell squares, below the grid lines
        ax.imshow(np.ma.masked_array(np.ones(grid.shape), mask=~mask), cmap=ListedColormap([colour]),
                  vmin=0, vmax=1, origin="upper", interpolation="nearest", extent=extent, zorder=0.5)
    # the line width follows the cell size, so the path stays thinner than a corridor on large maps
    cell_pt = _cell_points(ax, grid)
    width = float(np.clip(0.3 * cell_pt, 0.8, style.PATH_WIDTH))
    if show_raw and result.found:
        raw = np.asarray(result.raw_waypoints)
        if raw.shape != result.waypoints.shape or np.any(raw != result.waypoints):
            ax.plot(raw[:, 0], raw[:, 1], color=style.PATH, linewidth=0.6 * width, linestyle="--",
                    alpha=0.7, zorder=3, solid_capstyle="round")
    if result.found and len(result.waypoints) > 1:
        wps = np.asarray(result.waypoints)
        ax.plot(wps[:, 0], wps[:, 1], color=style.PATH, linewidth=width, zorder=4,
                solid_joinstyle="round", solid_capstyle="round")
        turns = _turns(wps)
        if len(turns):
            dot = float(np.clip(0.35 * cell_pt, 2.0, 5.0))
            ax.plot(turns[:, 0], turns[:, 1], linestyle="none", marker="o", markersize=dot,
                    color=style.PATH, zorder=4)
    return ax


def save_plan_png(grid, result, path: str | os.PathLike, title=None, show_open=True, show_raw=False,
                  dpi: int = style.DPI) -> Path:
    """Draw ``result`` on ``grid`` (see :func:`draw_plan`) into the PNG file ``path``; returns the path."""
    path = Path(path)
    ax = draw_plan(grid, result, title=title, show_open=show_open, show_raw=show_raw)
    fig = ax.figure
    fig.tight_layout()
    fig.savefig(path, dpi=dpi, format="png")
    return path


def save_plan_panels(grid, results, path: str | os.PathLike, titles=None, columns: int = 2,
                     show_raw=False, dpi: int = style.DPI) -> Path:
    """One panel per result, side by side (the paper's Figs. 8-10 (a)-(d)); returns the path written."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    n = len(results)
    cols = max(1, min(columns, n))
    rows = -(-n // cols)
    panel = style.FIG_INCHES * 0.9
    aspect = grid.height / grid.width
    fig = Figure(figsize=(cols * panel + 0.5, rows * (panel * aspect + 0.6)), dpi=dpi)
    FigureCanvasAgg(fig)
    for k, res in enumerate(results):
        ax = fig.add_subplot(rows, cols, k + 1)
        title = None if titles is None else titles[k]
        draw_plan(grid, res, ax=ax, title=title, show_raw=show_raw)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi, format="png")
    return path
