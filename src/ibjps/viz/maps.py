"""Drawing an occupancy grid in the paper's style: obstacles black, free white, start a red circle,
target a green star, x to the right and row 0 at the top.

matplotlib is imported inside the functions (so ``import ibjps`` stays fast) and only through
:class:`matplotlib.figure.Figure` with the Agg canvas, so no window is ever opened and the global pyplot
state is left alone.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ibjps.viz import style


def new_figure(grid, inches: float = style.FIG_INCHES, dpi: int = style.DPI):
    """An off-screen (Agg) figure sized to the map's aspect ratio, with no axes yet."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    w, h = grid.width, grid.height
    scale = inches / max(w, h)
    fig = Figure(figsize=(max(2.5, w * scale + 1.2), max(2.5, h * scale + 0.9)), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def _cell_points(ax, grid) -> float:
    """The size of one cell on ``ax``, in points."""
    fig = ax.figure
    bbox = ax.get_position()
    w_in, h_in = fig.get_size_inches()
    return 72.0 * min(bbox.width * w_in / grid.width, bbox.height * h_in / grid.height)


def _marker_size(ax, grid, scale: float = 1.0) -> float:
    size = style.MARKER_CELL_FRACTION * _cell_points(ax, grid) * scale
    return float(np.clip(size, style.MARKER_MIN_PT * scale, style.MARKER_MAX_PT * scale))


def _cell(cell, what: str) -> tuple[float, float]:
    try:
        x, y = cell
        return float(x), float(y)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a cell (x, y), got {cell!r}") from None


def draw_map(grid, ax=None, start=None, goal=None, title=None):
    """Draw ``grid`` on ``ax`` (a new off-screen figure if ``None``) and return the axes.

    Cell ``(x, y)`` is centred on data coordinates ``(x, y)``, x to the right, row 0 at the top
    (``imshow(origin="upper")``), so other layers can plot cell coordinates straight on top.
    ``start`` / ``goal`` are cells ``(x, y)``, drawn as a red circle and a green star.
    """
    from matplotlib.colors import ListedColormap

    if ax is None:
        ax = new_figure(grid).add_subplot()
    w, h = grid.width, grid.height
    image = grid.blocked.astype(np.uint8)
    if grid.unknown is not None:
        image[grid.unknown] = 2
    ax.imshow(image, cmap=ListedColormap([style.FREE, style.OBSTACLE, style.UNKNOWN]), vmin=0, vmax=2,
              origin="upper", interpolation="nearest", extent=(-0.5, w - 0.5, h - 0.5, -0.5))
    if max(w, h) <= style.GRID_LINES_MAX_CELLS:
        ax.set_xticks(np.arange(-0.5, w, 1.0), minor=True)
        ax.set_yticks(np.arange(-0.5, h, 1.0), minor=True)
        ax.grid(which="minor", color=style.GRID_LINE, linewidth=style.GRID_LINE_WIDTH)
        ax.tick_params(which="minor", length=0)
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cell)")
    ax.set_ylabel("y (cell)")
    for cell, what, marker, scale in ((start, "start", style.START, 1.0),
                                      (goal, "goal", style.GOAL, style.STAR_SCALE)):
        if cell is None:
            continue
        x, y = _cell(cell, what)
        ax.plot([x], [y], linestyle="none", markersize=_marker_size(ax, grid, scale), zorder=5, **marker)
        # the label sits on the side facing the map's centre, like the paper's "Start" / "Target"
        dx = 0.8 if x < w / 2 else -0.8
        dy = -0.8 if y > h / 2 else 0.8
        ax.annotate(marker["label"], (x, y), xytext=(x + dx, y + dy), fontsize=style.LABEL_FONT_SIZE,
                    color=marker["markeredgecolor"], ha="left" if dx > 0 else "right",
                    va="bottom" if dy < 0 else "top", zorder=6,
                    bbox=dict(boxstyle="round,pad=0.15", facecolor="white", edgecolor="none", alpha=0.8))
    if title:
        ax.set_title(title)
    return ax


def save_map_png(grid, path: str | os.PathLike, start=None, goal=None, title=None,
                 dpi: int = style.DPI) -> Path:
    """Draw ``grid`` (see :func:`draw_map`) into the PNG file ``path`` and return its path."""
    path = Path(path)
    ax = draw_map(grid, start=start, goal=goal, title=title)
    fig = ax.figure
    fig.tight_layout()
    fig.savefig(path, dpi=dpi, format="png")
    return path
