"""The any-angle (true Euclidean) shortest path on an occupancy grid: a lower bound for every grid path.

Movement rule: a path runs from the centre of the start cell to the centre of the goal cell and **never
enters a blocked cell's interior** and **never passes between two blocked cells that touch only at a
corner**. It may touch a blocked cell's boundary and run along an edge between a blocked and a free cell,
but not along an edge between two blocked cells (that is inside the blocked region). Cells outside the map
count as blocked. Every 8-connected path obeying the no-corner-cutting rule, and every line-of-sight-pruned
path of :mod:`ibjps.path.prune`, is such a path, so :func:`any_angle_length` bounds their lengths from below.

Method: the shortest path among polygonal obstacles bends only at convex obstacle corners, here the grid
points (cell corners) with exactly one of their four cells blocked. The visibility graph over these corners
(plus start and goal) is built once, its edges weighted by Euclidean length, and solved with
``scipy.sparse.csgraph.dijkstra``. Only *tangent* edges are kept: at a corner whose blocked cell lies in
quadrant ``(ox, oy)``, a segment in direction ``(wx, wy)`` can be part of a taut path only if the line does
not cut the cell's corner cone, i.e. ``wx * wy * ox * oy <= 0``.

Visibility is exact: all coordinates are doubled (cell ``(x, y)`` is the square ``[2x, 2x+2] x [2y, 2y+2]``,
its centre ``(2x+1, 2y+1)``, grid points are even), the segment is cut at its crossings with the grid lines
(integer numerators over a common denominator) and each open piece and each grid point passed is checked
with integer arithmetic. Cost: building checks O(N^2) corner pairs, each O(W + H) at worst (most stop at
the first obstacle); a query checks O(N) segments and runs Dijkstra on the graph with start and goal added.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from ibjps.path.metrics import path_length

__all__ = ["AnyAngleOracle", "any_angle_length", "convex_corners", "polyline_length", "segment_visible"]

#: Default limit on the number of convex corners (graph nodes); building is O(N^2) pair checks.
DEFAULT_MAX_CORNERS = 20000


def _padded_blocked(blocked: np.ndarray) -> np.ndarray:
    h, w = blocked.shape
    bp = np.ones((h + 2, w + 2), dtype=np.uint8)  # the ring outside the map is blocked
    bp[1:-1, 1:-1] = blocked
    return bp


def convex_corners(blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convex corners of the blocked region (outside the map counts as blocked).

    Returns ``(points, quadrant)``: ``points`` (N, 2) int64 doubled coordinates ``(X, Y)`` of the grid points
    with exactly one blocked cell among the four around them, ``quadrant`` (N, 2) int64 the direction
    ``(ox, oy)`` (each +-1) from the point into its blocked cell.
    """
    bp = _padded_blocked(np.asarray(blocked, dtype=bool)).astype(np.int64)
    # grid point (i, j), i in 0..W, j in 0..H, is surrounded by cells (i-1|i, j-1|j) = bp[j|j+1, i|i+1]
    nw, ne = bp[:-1, :-1], bp[:-1, 1:]
    sw, se = bp[1:, :-1], bp[1:, 1:]
    count = nw + ne + sw + se
    j, i = np.nonzero(count == 1)
    ox = np.where(ne[j, i] | se[j, i], 1, -1)
    oy = np.where(sw[j, i] | se[j, i], 1, -1)
    points = np.stack([2 * i, 2 * j], axis=1).astype(np.int64)
    quadrant = np.stack([ox, oy], axis=1).astype(np.int64)
    return points, quadrant


@njit(cache=True, inline="always")
def _line_t(line, p, d_other, D):
    """The segment parameter (times ``D``) where it meets grid line ``line`` of one axis, ``D + 1`` when that is
    not before its end (``p`` its start on that axis, ``d_other`` its extent on the other, at least 1)."""
    n = abs(line - p) * d_other
    return n if n < D else D + 1


@njit(cache=True, inline="always")
def _first_line(p, a, s, d_other, D):
    """The first grid line (even coordinate) strictly beyond ``p`` along one axis of a segment of extent ``a``
    and direction ``s`` on that axis, and its :func:`_line_t`; (0, D + 1) when the segment does not move along
    it."""
    if a == 0:
        return 0, D + 1
    line = p + s if p % 2 != 0 else p + 2 * s
    return line, _line_t(line, p, d_other, D)


@njit(cache=True)
def _visible(bp, px, py, qx, qy):
    """Exact visibility between doubled-coordinate points p and q on the padded blocked grid ``bp``
    (``bp[y + 1, x + 1]`` = cell (x, y) blocked, the ring outside blocked). The open segment may not meet
    a blocked cell's open square, an edge shared by two blocked cells, or a grid point whose blocked cells
    are exactly one diagonal pair."""
    dx = qx - px
    dy = qy - py
    if dx == 0 and dy == 0:
        return True
    ax = abs(dx)
    ay = abs(dy)
    sx = 1 if dx > 0 else -1
    sy = 1 if dy > 0 else -1
    Dx = ax if ax > 0 else 1
    Dy = ay if ay > 0 else 1
    D = Dx * Dy  # t = n / D along the segment
    # the next vertical (even X) and horizontal (even Y) grid lines strictly beyond p in the direction of travel
    X, nxv = _first_line(px, ax, sx, Dy, D)
    Y, nyv = _first_line(py, ay, sy, Dx, D)
    prev = 0
    D2 = 2 * D
    D4 = 4 * D
    while True:
        nxt = min(nxv, nyv, D)
        # the open piece (prev, nxt): its midpoint is at t = (prev + nxt) / (2D)
        m2 = prev + nxt
        xn = D2 * px + m2 * dx  # X coordinate times 2D
        yn = D2 * py + m2 * dy
        cx = xn // D4
        cy = yn // D4
        on_x = xn % D4 == 0  # on a vertical grid line X = 2 cx (only when dx == 0)
        on_y = yn % D4 == 0
        if on_x:
            if bp[cy + 1, cx] != 0 and bp[cy + 1, cx + 1] != 0:
                return False
        elif on_y:
            if bp[cy, cx + 1] != 0 and bp[cy + 1, cx + 1] != 0:
                return False
        elif bp[cy + 1, cx + 1] != 0:
            return False
        if nxt >= D:
            return True
        # the point at t = nxt / D: a grid point if both coordinates are even
        xe = D * px + nxt * dx
        ye = D * py + nxt * dy
        if xe % D2 == 0 and ye % D2 == 0:
            i = xe // D2
            j = ye // D2
            b00 = bp[j, i] != 0  # cell (i-1, j-1)
            b10 = bp[j, i + 1] != 0  # cell (i, j-1)
            b01 = bp[j + 1, i] != 0  # cell (i-1, j)
            b11 = bp[j + 1, i + 1] != 0  # cell (i, j)
            if (b00 and b11 and not b10 and not b01) or (b10 and b01 and not b00 and not b11):
                return False
        if nxv == nxt:
            X += 2 * sx
            nxv = _line_t(X, px, Dy, D)
        if nyv == nxt:
            Y += 2 * sy
            nyv = _line_t(Y, py, Dx, D)
        prev = nxt


@njit(cache=True)
def _build_edges(bp, pts, quad, i0, out_a, out_b):
    """Tangent, mutually visible pairs (i, j), i < j, for rows i = i0, i0+1, ... while a whole row still fits
    in the output buffers. Returns (pairs written, next row)."""
    n = pts.shape[0]
    cap = out_a.shape[0]
    k = 0
    i = i0
    while i < n and cap - k >= n - i - 1:
        px = pts[i, 0]
        py = pts[i, 1]
        oi = quad[i, 0] * quad[i, 1]
        for j in range(i + 1, n):
            wx = pts[j, 0] - px
            wy = pts[j, 1] - py
            s = wx * wy
            if s * oi > 0 or s * quad[j, 0] * quad[j, 1] > 0:
                continue  # not tangent at one end
            if _visible(bp, px, py, pts[j, 0], pts[j, 1]):
                out_a[k] = i
                out_b[k] = j
                k += 1
        i += 1
    return k, i


@njit(cache=True)
def _visible_from(bp, pts, quad, px, py):
    """Which nodes see the doubled point p along a segment tangent at the node."""
    n = pts.shape[0]
    out = np.zeros(n, dtype=np.bool_)
    for j in range(n):
        wx = pts[j, 0] - px
        wy = pts[j, 1] - py
        if wx * wy * quad[j, 0] * quad[j, 1] > 0:
            continue
        out[j] = _visible(bp, px, py, pts[j, 0], pts[j, 1])
    return out


def segment_visible(blocked: np.ndarray, p, q) -> bool:
    """Exact visibility (the any-angle rule) between points ``p`` and ``q`` given in doubled coordinates
    (cell (x, y) centre = (2x+1, 2y+1), grid points even)."""
    bp = _padded_blocked(np.asarray(blocked, dtype=bool))
    return bool(_visible(bp, int(p[0]), int(p[1]), int(q[0]), int(q[1])))


#: Euclidean length of a polyline ((k, 2) points): :func:`ibjps.path.metrics.path_length`, under the name this
#: module exports.
polyline_length = path_length


class AnyAngleOracle:
    """The any-angle shortest path on one map: builds the corner visibility graph once.

    Parameters
    ----------
    grid : GridMap
    max_corners : int
        Refuse (``ValueError``) maps with more convex corners than this: the build is O(N^2) pair checks.

    Attributes: ``n_corners``, ``n_edges``, ``build_time_s``.
    """

    def __init__(self, grid, max_corners: int = DEFAULT_MAX_CORNERS):
        t0 = time.perf_counter()
        self.grid = grid
        self._blocked = np.asarray(grid.blocked, dtype=bool)
        self._bp = _padded_blocked(self._blocked)
        self._pts, self._quad = convex_corners(self._blocked)
        n = len(self._pts)
        if n > max_corners:
            raise ValueError(f"map has {n} convex corners, more than max_corners={max_corners}; the visibility "
                             "graph build is O(N^2) — pass a larger max_corners to build it anyway")
        parts_a, parts_b = [], []
        i = 0
        cap = max(4 * n, 1024)
        while i < n:
            out_a = np.empty(max(cap, n), dtype=np.int64)
            out_b = np.empty_like(out_a)
            k, i = _build_edges(self._bp, self._pts, self._quad, i, out_a, out_b)
            parts_a.append(out_a[:k].copy())
            parts_b.append(out_b[:k].copy())
            cap *= 2
        a = np.concatenate(parts_a) if parts_a else np.empty(0, dtype=np.int64)
        b = np.concatenate(parts_b) if parts_b else np.empty(0, dtype=np.int64)
        d = self._pts[b] - self._pts[a]
        self._ea, self._eb = a, b
        self._ew = np.hypot(d[:, 0], d[:, 1]) / 2.0  # doubled -> cells
        self.n_corners = n
        self.n_edges = len(a)
        self.build_time_s = time.perf_counter() - t0

    def _solve(self, start, goal):
        s = self.grid.check_cell(start, "start")
        g = self.grid.check_cell(goal, "goal")
        sp = (2 * s[0] + 1, 2 * s[1] + 1)
        gp = (2 * g[0] + 1, 2 * g[1] + 1)
        if s == g:
            return 0.0, [sp]
        n = self.n_corners
        if _visible(self._bp, sp[0], sp[1], gp[0], gp[1]):
            return math.dist(sp, gp) / 2.0, [sp, gp]
        vs = np.nonzero(_visible_from(self._bp, self._pts, self._quad, sp[0], sp[1]))[0]
        vg = np.nonzero(_visible_from(self._bp, self._pts, self._quad, gp[0], gp[1]))[0]
        if len(vs) == 0 or len(vg) == 0:
            return math.inf, []
        ws = np.hypot(*(self._pts[vs] - np.array(sp)).T) / 2.0
        wg = np.hypot(*(self._pts[vg] - np.array(gp)).T) / 2.0
        rows = np.concatenate([self._ea, np.full(len(vs), n), np.full(len(vg), n + 1)])
        cols = np.concatenate([self._eb, vs, vg])
        # scipy drops explicit zeros; a corner at distance 0 from a centre cannot happen (centres are odd)
        w = np.concatenate([self._ew, ws, wg])
        graph = csr_matrix((w, (rows, cols)), shape=(n + 2, n + 2))
        dist, pred = dijkstra(graph, directed=False, indices=n, return_predecessors=True)
        if not np.isfinite(dist[n + 1]):
            return math.inf, []
        chain = [n + 1]
        while chain[-1] != n:
            chain.append(int(pred[chain[-1]]))
        pts = [gp if k == n + 1 else sp if k == n else tuple(int(v) for v in self._pts[k]) for k in chain[::-1]]
        return float(dist[n + 1]), pts

    def length(self, start, goal) -> float:
        """Any-angle shortest length (cells) between the centres of cells ``start`` and ``goal``; inf if
        unreachable."""
        return self._solve(start, goal)[0]

    def path(self, start, goal) -> np.ndarray:
        """The shortest polyline as a (k, 2) float array of points in cell coordinates (cell centres are
        integers, corners half-integers), start centre first; empty (0, 2) if unreachable."""
        pts = self._solve(start, goal)[1]
        if not pts:
            return np.empty((0, 2), dtype=float)
        return np.asarray(pts, dtype=float) / 2.0 - 0.5


def any_angle_length(grid, start, goal, max_corners: int = DEFAULT_MAX_CORNERS) -> float:
    """One-off :meth:`AnyAngleOracle.length` (builds the graph; keep an oracle for repeated queries)."""
    return AnyAngleOracle(grid, max_corners=max_corners).length(start, goal)
