"""Benchmark figures: search time against optimal length per planner, and speed-up over a baseline planner.

Both on log-log axes: a thinned scatter of the queries (at most ``MAX_POINTS`` per planner, chosen evenly so
the figure stays small) and the median per logarithmic length bin as a line. Off-screen (Agg) only; matplotlib
is imported inside the functions, like :mod:`ibjps.viz.maps` (lazy: slow to import, only drawing needs it).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ibjps.viz import style

MAX_POINTS = 4000
N_BINS = 16
_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink",
            "tab:gray", "tab:olive", "tab:cyan")


def _figure():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.6), dpi=style.DPI)
    FigureCanvasAgg(fig)
    return fig


def _clean(x, y):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    return x[ok], y[ok]


def _thin(x, y, n: int = MAX_POINTS):
    if x.size <= n:
        return x, y
    idx = np.linspace(0, x.size - 1, n).round().astype(int)
    return x[idx], y[idx]


def _binned_median(x, y, edges):
    centres, medians = [], []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = (x >= lo) & (x < hi)
        if np.count_nonzero(sel) >= 3:
            centres.append(float(np.sqrt(lo * hi)))
            medians.append(float(np.median(y[sel])))
    return np.array(centres), np.array(medians)


def _draw(ax, series: dict, unit_scale: float):
    xs = [v for x, _ in (_clean(*s) for s in series.values()) for v in (x.min(), x.max()) if x.size]
    if not xs:
        ax.text(0.5, 0.5, "no data", ha="center", va="center", transform=ax.transAxes)
        return
    lo, hi = min(xs), max(xs)
    edges = np.geomspace(lo, hi * 1.0001, N_BINS + 1) if hi > lo else np.array([lo * 0.9, hi * 1.1])
    for k, (name, (x, y)) in enumerate(series.items()):
        x, y = _clean(x, y)
        if not x.size:
            continue
        colour = _COLOURS[k % len(_COLOURS)]
        tx, ty = _thin(x, y)
        ax.scatter(tx, ty * unit_scale, s=3, alpha=0.3, color=colour, linewidths=0, rasterized=True)
        cx, my = _binned_median(x, y, edges)
        ax.plot(cx, my * unit_scale, "-o", color=colour, markersize=3, linewidth=1.6,
                label=f"{name} (n={x.size})")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.grid(True, which="both", color=style.GRID_LINE, linewidth=style.GRID_LINE_WIDTH)
    ax.legend(fontsize=8, loc="best")
    ax.set_xlabel("optimal length (cells)")


def save_time_vs_length_png(series: dict, path: str | os.PathLike, title: str | None = None) -> Path:
    """``series``: planner -> (optimal lengths, times in seconds). Writes a log-log PNG and returns its path."""
    fig = _figure()
    ax = fig.add_subplot()
    _draw(ax, series, 1e6)
    ax.set_ylabel("time per query (µs)")
    ax.set_title(title or "time vs optimal length (points: queries; line: median per length bin)", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    return path


def save_speedup_png(series: dict, baseline: str, path: str | os.PathLike, title: str | None = None) -> Path:
    """``series``: planner -> (optimal lengths, baseline time / planner time per query). Log-log PNG."""
    fig = _figure()
    ax = fig.add_subplot()
    _draw(ax, series, 1.0)
    ax.axhline(1.0, color="black", linewidth=0.8)
    ax.set_ylabel(f"speed-up over {baseline} (x)")
    ax.set_title(title or f"speed-up over {baseline} per query (line: median per length bin)", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    return path
