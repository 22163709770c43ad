"""Line of sight between cell centres, and the dense cells a segment passes through.

Line of sight (used by pruning, Sec. 3.2): the straight segment between the two cell centres touches no
blocked cell's *closed* square. Where the segment passes exactly through a cell corner, the two other cells
sharing that corner are touched too, so both must be free: for 8-direction moves this is exactly the
no-corner-cutting rule. The traversal is exact (integer arithmetic, no sampling).

The other grid walk, :func:`dda_start` / :func:`dda_step` (Amanatides and Woo's float traversal from any
point along any direction), is the laser's: the local map's ray clearing, the simulator's laser and the
blind-corner limit use it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _next_crossing(ix, iy, nx, ny):
    """Which grid line a segment of |dx| = nx, |dy| = ny cells, having crossed ``ix`` vertical and ``iy``
    horizontal lines, crosses next: -1 a vertical one, 1 a horizontal one, 0 both at once (a cell corner).
    The next vertical line is at t = (2 ix + 1) / (2 nx), the next horizontal one at (2 iy + 1) / (2 ny);
    comparing them in integers keeps the traversal exact."""
    if iy >= ny:
        return -1
    if ix >= nx:
        return 1
    lhs = (2 * ix + 1) * ny
    rhs = (2 * iy + 1) * nx
    return -1 if lhs < rhs else (1 if lhs > rhs else 0)


@njit(cache=True, inline="always")
def _steps(ax, ay, bx, by):
    """From cell a to cell b: the step on each axis (-1, 0 or 1) and the number of cells to go, (sx, sy, nx, ny)."""
    dx = bx - ax
    dy = by - ay
    return (dx > 0) - (dx < 0), (dy > 0) - (dy < 0), abs(dx), abs(dy)


@njit(cache=True)
def los_padded(pas, Wp, ax, ay, bx, by):
    """Line of sight on a padded grid (``pas[(y+1)*Wp + x+1] != 0`` = free) between map cells a and b."""
    sx, sy, nx, ny = _steps(ax, ay, bx, by)
    x = ax
    y = ay
    if pas[(y + 1) * Wp + x + 1] == 0:
        return False
    ix = 0  # vertical grid lines crossed so far
    iy = 0  # horizontal grid lines crossed so far
    while ix < nx or iy < ny:
        c = _next_crossing(ix, iy, nx, ny)
        if c < 0:
            x += sx
            ix += 1
        elif c > 0:
            y += sy
            iy += 1
        else:  # exactly through a corner: the two side cells touch the segment
            if pas[(y + 1) * Wp + x + sx + 1] == 0 or pas[(y + sy + 1) * Wp + x + 1] == 0:
                return False
            x += sx
            y += sy
            ix += 1
            iy += 1
        if pas[(y + 1) * Wp + x + 1] == 0:
            return False
    return True


@njit(cache=True)
def segment_cells(ax, ay, bx, by):
    """The cells whose squares the open segment between cell centres a and b passes through, in order
    (an exact corner crossing steps diagonally). Returns an (n, 2) int64 array including a and b."""
    sx, sy, nx, ny = _steps(ax, ay, bx, by)
    out = np.empty((nx + ny + 1, 2), dtype=np.int64)
    x = ax
    y = ay
    out[0, 0] = x
    out[0, 1] = y
    n = 1
    ix = 0
    iy = 0
    while ix < nx or iy < ny:
        c = _next_crossing(ix, iy, nx, ny)
        if c <= 0:
            x += sx
            ix += 1
        if c >= 0:
            y += sy
            iy += 1
        out[n, 0] = x
        out[n, 1] = y
        n += 1
    return out[:n].copy()


def padded_passable(blocked: np.ndarray) -> np.ndarray:
    """The flat uint8 passability array with a ring of blocked cells, as every kernel uses it."""
    h, w = blocked.shape
    pas = np.zeros((h + 2, w + 2), dtype=np.uint8)
    pas[1:-1, 1:-1] = ~blocked
    return pas.ravel()


def line_of_sight(grid, a, b) -> bool:
    """Whether cells ``a`` and ``b`` of ``grid`` (a GridMap) see each other (see module docstring)."""
    pas = padded_passable(grid.blocked)
    return bool(los_padded(pas, grid.width + 2, int(a[0]), int(a[1]), int(b[0]), int(b[1])))


@njit(cache=True, inline="always")
def dda_start(ax, ay, dx, dy):
    """Start of a float grid traversal (Amanatides-Woo) -- the laser's ray walk, unlike the exact
    centre-to-centre stepping of line of sight above -- from (ax, ay) along (dx, dy), grid units: the first cell
    ``(ix, iy)``, the steps ``(sx, sy)``, the ray parameter between two x / y cell borders ``(tdx, tdy)`` and
    the parameter of the first x / y border ``(tx, ty)``. Ties step in y (callers test ``tx < ty``)."""
    ix = int(math.floor(ax + 0.5))
    iy = int(math.floor(ay + 0.5))
    sx = 1 if dx > 0 else -1
    sy = 1 if dy > 0 else -1
    tdx = abs(1.0 / dx) if dx != 0.0 else 1e300
    tdy = abs(1.0 / dy) if dy != 0.0 else 1e300
    tx = ((ix + 0.5 * sx) - ax) / dx if dx != 0.0 else 1e300
    ty = ((iy + 0.5 * sy) - ay) / dy if dy != 0.0 else 1e300
    return ix, iy, sx, sy, tdx, tdy, tx, ty


@njit(cache=True, inline="always")
def dda_step(ix, iy, sx, sy, tdx, tdy, tx, ty):
    """One step of the traversal :func:`dda_start` began: the next cell ``(ix, iy)`` and the updated border
    parameters ``(tx, ty)``."""
    if tx < ty:
        return ix + sx, iy, tx + tdx, ty
    return ix, iy + sy, tx, ty + tdy
