"""An independent check of a cell path against the movement model.

Written from the rule alone (8-connected; a cardinal step costs 1, a diagonal step sqrt(2); without corner
cutting a diagonal step needs both cardinal cells it passes between free, with corner cutting at least one),
not from the planners' code, so that a planner bug cannot hide behind a shared helper. Plain numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class PathCheck:
    """The verdict on one path. ``reason`` is empty when ``valid``; ``length`` is the step-by-step cost
    (1 per cardinal step, sqrt(2) per diagonal step), computed even for an invalid path (``inf`` when some
    step is not a unit step)."""

    valid: bool
    reason: str
    length: float

    def __bool__(self) -> bool:
        return self.valid


def check_cells(blocked: np.ndarray, cells, start, goal, corner_cutting: bool = False) -> PathCheck:
    """Check a dense cell path ``cells`` ((N, 2) of ``(x, y)``) on ``blocked[y, x]``.

    The path must start at ``start`` and end at ``goal``, every cell must be on the map and free, every step
    must go to one of the 8 neighbours, and a diagonal step must respect the corner rule.
    """
    blocked = np.asarray(blocked, dtype=bool)
    c = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    if len(c) == 0:
        return PathCheck(False, "empty path", math.inf)
    h, w = blocked.shape
    x, y = c[:, 0], c[:, 1]
    d = np.diff(c, axis=0)
    adx, ady = np.abs(d[:, 0]), np.abs(d[:, 1])
    unit = (adx <= 1) & (ady <= 1) & ((adx + ady) > 0)
    diag = unit & (adx == 1) & (ady == 1)
    n_diag = int(np.count_nonzero(diag))
    length = (int(np.count_nonzero(unit)) - n_diag) + SQRT2 * n_diag if unit.all() else math.inf
    if tuple(c[0]) != tuple(start):
        return PathCheck(False, f"starts at {tuple(int(v) for v in c[0])}, not {tuple(start)}", length)
    if tuple(c[-1]) != tuple(goal):
        return PathCheck(False, f"ends at {tuple(int(v) for v in c[-1])}, not {tuple(goal)}", length)
    inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    if not inside.all():
        k = int(np.argmin(inside))
        return PathCheck(False, f"cell ({x[k]}, {y[k]}) is off the map", length)
    free = ~blocked[y, x]
    if not free.all():
        k = int(np.argmin(free))
        return PathCheck(False, f"cell ({x[k]}, {y[k]}) is blocked", length)
    if not unit.all():
        k = int(np.argmin(unit))
        return PathCheck(False, f"step ({x[k]}, {y[k]}) -> ({x[k + 1]}, {y[k + 1]}) is not to a neighbour", length)
    if n_diag:
        x0, y0 = x[:-1][diag], y[:-1][diag]
        x1, y1 = x[1:][diag], y[1:][diag]
        side_a = ~blocked[y0, x1]
        side_b = ~blocked[y1, x0]
        ok = (side_a | side_b) if corner_cutting else (side_a & side_b)
        if not ok.all():
            k = int(np.argmin(ok))
            return PathCheck(False, f"corner cut at ({x0[k]}, {y0[k]}) -> ({x1[k]}, {y1[k]})", length)
    return PathCheck(True, "", length)


def densify(points) -> np.ndarray:
    """Expand ``(x, y)`` waypoints joined by straight or diagonal runs into unit steps (vectorised). A segment
    that is not such a run is left as one jump, so :func:`check_cells` reports it; repeated waypoints are
    dropped."""
    p = np.asarray(points, dtype=np.int64).reshape(-1, 2)
    if len(p) < 2:
        return p.copy()
    d = np.diff(p, axis=0)
    adx, ady = np.abs(d[:, 0]), np.abs(d[:, 1])
    n = np.maximum(adx, ady)
    run = (adx == 0) | (ady == 0) | (adx == ady)
    step = np.where(run[:, None], np.sign(d), d)  # a non-run segment: one step of its whole extent
    n = np.where(run, n, 1)
    seg = np.repeat(np.arange(len(d)), n)
    k = np.arange(1, seg.size + 1) - np.repeat(np.cumsum(n) - n, n)
    return np.concatenate([p[:1], p[seg] + step[seg] * k[:, None]])
