"""The robot's local map: the known static map plus the obstacles its laser has sensed, and exact clearance.

Cells sensed as hit are marked; cells a beam with a return passes through are cleared (costmap_2d's raytrace
clearing), so a moving obstacle leaves no trail where the laser sees something behind it. A hit lies on a
surface give or take the range noise (:meth:`LocalMap.update_scan`): the cell marked is the one that far
behind it, and the cells within that band before it are not cleared. Clearance is the exact Euclidean
distance from a point to the nearest blocked cell *square* (cells outside the map count as blocked): a
centre-distance transform gives a lower bound that skips the exact search for points far from everything.

Coordinates: world metres (ROS, y up) at the API; the kernels work in grid units, where cell (x, y) covers
``[x - 0.5, x + 0.5] x [y - 0.5, y + 0.5]`` (x = column, y = row, row 0 at the top), so a world point maps to
``gx = u / res - 0.5``, ``gy = H - v / res - 0.5`` with (u, v) the point in the map frame.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy import ndimage

from ibjps.grid.gridmap import GridMap
from ibjps.path.los import dda_start, dda_step

SQRT1_2 = math.sqrt(0.5)


@njit(cache=True, inline="always")
def world_to_grid(wx, wy, tf):
    """World point -> continuous grid coordinates; ``tf`` = (ox, oy, cos, sin, res, height)."""
    du = wx - tf[0]
    dv = wy - tf[1]
    u = tf[2] * du + tf[3] * dv
    v = -tf[3] * du + tf[2] * dv
    return u / tf[4] - 0.5, tf[5] - v / tf[4] - 0.5


@njit(cache=True)
def point_clearance(blocked, dist_lb, gx, gy, cap):
    """min(cap, distance in cells from (gx, gy) to the nearest blocked square); outside the map is blocked.

    ``dist_lb[y, x]`` is the distance from the centre of cell (x, y) to the nearest blocked centre (cells)."""
    H, W = blocked.shape
    cx = int(math.floor(gx + 0.5))
    cy = int(math.floor(gy + 0.5))
    if cx < 0 or cy < 0 or cx >= W or cy >= H:
        return 0.0
    if blocked[cy, cx]:
        return 0.0
    off = math.hypot(gx - cx, gy - cy)
    lb = dist_lb[cy, cx] - off - SQRT1_2
    if lb >= cap:
        return cap
    # a blocked centre lies within dist_lb + off of the point: nothing farther can be nearer than it
    reach = min(cap, dist_lb[cy, cx] + off)
    k = int(math.ceil(reach + 1.5))  # a square within reach: centre within reach + 0.71
    best = cap
    for y in range(cy - k, cy + k + 1):
        dy = abs(gy - y) - 0.5
        if dy < 0.0:
            dy = 0.0
        if dy >= best:
            continue
        for x in range(cx - k, cx + k + 1):
            if 0 <= x < W and 0 <= y < H and not blocked[y, x]:
                continue
            dx = abs(gx - x) - 0.5
            if dx < 0.0:
                dx = 0.0
            d = math.hypot(dx, dy)
            if d < best:
                best = d
    return best


@njit(cache=True, inline="always")
def segment_projection(px, py, ax, ay, ex, ey):
    """Where the point p comes nearest the segment from a along e = b - a: the fraction u in [0, 1] (0 for a
    segment of no length). The one point-to-segment rule of the local planner (the DWA kernel, the clearance
    kernels and the navigator's turn test use it)."""
    L2 = ex * ex + ey * ey
    if L2 > 0.0:
        return min(1.0, max(0.0, ((px - ax) * ex + (py - ay) * ey) / L2))
    return 0.0


@njit(cache=True, inline="always")
def point_segment_distance(px, py, ax, ay, bx, by):
    """Distance from point p to segment a-b (any units)."""
    ex, ey = bx - ax, by - ay
    u = segment_projection(px, py, ax, ay, ex, ey)
    return math.hypot(px - ax - u * ex, py - ay - u * ey)


@njit(cache=True, inline="always")
def _pt_box(px, py, x, y):
    dx = max(abs(px - x) - 0.5, 0.0)
    dy = max(abs(py - y) - 0.5, 0.0)
    return math.hypot(dx, dy)


@njit(cache=True)
def segment_square_distance(ax, ay, bx, by, x, y):
    """Exact distance from segment a-b to the square of cell (x, y) (0 when they meet). Two disjoint convex
    shapes are nearest at a vertex of one of them: an end of the segment or a corner of the square."""
    # Liang-Barsky: does the segment enter [x-0.5, x+0.5] x [y-0.5, y+0.5]?
    t0, t1 = 0.0, 1.0
    dx, dy = bx - ax, by - ay
    meets = True
    for k in range(4):
        if k == 0:
            pk, qk = -dx, ax - (x - 0.5)
        elif k == 1:
            pk, qk = dx, (x + 0.5) - ax
        elif k == 2:
            pk, qk = -dy, ay - (y - 0.5)
        else:
            pk, qk = dy, (y + 0.5) - ay
        if pk == 0.0:
            if qk < 0.0:
                meets = False
                break
        else:
            r = qk / pk
            if pk < 0.0:
                t0 = max(t0, r)
            else:
                t1 = min(t1, r)
            if t0 > t1:
                meets = False
                break
    if meets:
        return 0.0
    d = min(_pt_box(ax, ay, x, y), _pt_box(bx, by, x, y))
    d = min(d, point_segment_distance(x - 0.5, y - 0.5, ax, ay, bx, by),
            point_segment_distance(x + 0.5, y - 0.5, ax, ay, bx, by))
    return min(d, point_segment_distance(x - 0.5, y + 0.5, ax, ay, bx, by),
               point_segment_distance(x + 0.5, y + 0.5, ax, ay, bx, by))


@njit(cache=True)
def segment_clearance(blocked, ax, ay, bx, by, cap):
    """min(cap, exact distance in cells from segment a-b (grid units) to the nearest blocked square); cells
    off the map count as blocked."""
    H, W = blocked.shape
    k = int(math.ceil(cap + 0.5))
    x_lo = int(math.floor(min(ax, bx) + 0.5)) - k
    x_hi = int(math.floor(max(ax, bx) + 0.5)) + k
    y_lo = int(math.floor(min(ay, by) + 0.5)) - k
    y_hi = int(math.floor(max(ay, by) + 0.5)) + k
    best = cap
    for y in range(y_lo, y_hi + 1):
        for x in range(x_lo, x_hi + 1):
            if 0 <= x < W and 0 <= y < H and not blocked[y, x]:
                continue
            d = segment_square_distance(ax, ay, bx, by, x, y)
            if d < best:
                best = d
                if best == 0.0:
                    return 0.0
    return best


@njit(cache=True)
def prune_with_clearance(blocked, cells, clearance_cells):
    """The paper's redundant-waypoint pruning (:func:`ibjps.path.prune.prune_padded`) for a robot with a
    radius: a waypoint is dropped when the segment from the last kept one to the next keeps
    ``clearance_cells`` from every blocked square (the strict line of sight lets a segment graze a corner).
    ``cells`` (K, 2) int, a dense 8-connected cell path, whose own steps keep half a cell of clearance."""
    k = cells.shape[0]
    if k <= 2:
        return cells.copy()
    keep = np.zeros(k, dtype=np.bool_)
    keep[0] = True
    keep[k - 1] = True
    anchor = 0
    for i in range(1, k - 1):
        ax, ay = float(cells[anchor, 0]), float(cells[anchor, 1])
        bx, by = float(cells[i + 1, 0]), float(cells[i + 1, 1])
        if segment_clearance(blocked, ax, ay, bx, by, clearance_cells + 1e-6) < clearance_cells:
            keep[i] = True
            anchor = i
    return cells[keep].copy()


@njit(cache=True)
def _clearances(blocked, dist_lb, gxs, gys, cap, out):
    for i in range(gxs.shape[0]):
        out[i] = point_clearance(blocked, dist_lb, gxs[i], gys[i], cap)


@njit(cache=True)
def _raytrace(sensed, static_blocked, gx0, gy0, gxs, gys, hits, mxs, mys, mark, margin, free_t, now):
    """Clear the sensed cells each beam from (gx0, gy0) to (gxs[i], gys[i]) passed through, then mark the
    cells (mxs[i], mys[i]) of the beams with ``mark[i]``. Returns the number of cells whose state changed.

    A beam that hit something clears only the cells it left at least ``margin`` (grid units) before its end:
    the measured range is the surface's give or take the sensor's noise, so the cell of a surface that lies
    on a cell border may be reached or not by a noisy beam, and must not be cleared by the short ones. A
    beam without a return clears nothing: a missing return (a dark or glancing surface) reads like max
    range, and would clear the obstacle it missed (costmap_2d's ``inf_is_valid: false``). Clearing all beams
    before marking any (as costmap_2d's obstacle layer does) keeps a cell that this scan saw as an obstacle:
    a neighbouring beam that grazes its corner would otherwise clear it again. ``free_t[y, x]`` records when
    a beam last crossed the middle of the cell (seen free at time ``now``)."""
    H, W = sensed.shape
    changed = 0
    for i in range(gxs.shape[0]):
        ax, ay, bx, by = gx0, gy0, gxs[i], gys[i]
        dx, dy = bx - ax, by - ay
        length = math.hypot(dx, dy)
        if length <= 0.0:
            continue
        if not hits[i]:
            continue  # no return: nothing was measured (a missing return reads like max range), nothing cleared
        # beam parameter (0 at the origin, 1 at the end) up to which a cell must have been left to be cleared
        t_clear = 1.0 - margin / length
        ix, iy, sx, sy, tdx, tdy, tx, ty = dda_start(ax, ay, dx, dy)
        while True:
            t_exit = min(tx, ty)
            if t_exit > t_clear:
                break
            if 0 <= ix < W and 0 <= iy < H:
                # "seen free" only where the beam crosses the middle of the cell, never a grazed corner
                if abs((ix - ax) * dy - (iy - ay) * dx) / length < 0.35:
                    free_t[iy, ix] = now
                if sensed[iy, ix]:
                    sensed[iy, ix] = 0
                    changed += 1
            if t_exit >= 1.0:
                break
            ix, iy, tx, ty = dda_step(ix, iy, sx, sy, tdx, tdy, tx, ty)
    for i in range(gxs.shape[0]):
        if mark[i]:
            ex = int(math.floor(mxs[i] + 0.5))
            ey = int(math.floor(mys[i] + 0.5))
            if 0 <= ex < W and 0 <= ey < H and not sensed[ey, ex] and not static_blocked[ey, ex]:
                sensed[ey, ex] = 1
                changed += 1
    return changed


def behind_surface(origin_xy, end_xy, tolerance_m: float) -> np.ndarray:
    """(N, 2) the points ``tolerance_m`` further along each beam from ``origin_xy`` than its end: where a hit
    on a surface, give or take the range noise, lies inside the body (the cell the local map marks)."""
    o = np.asarray(origin_xy, dtype=np.float64).reshape(-1)[:2]
    end = np.asarray(end_xy, dtype=np.float64).reshape(-1, 2)
    d = end - o[None, :]
    n = np.hypot(d[:, 0], d[:, 1])
    n[n == 0] = 1.0
    return end + (float(tolerance_m) / n)[:, None] * d


def disc_windows(shape, centres_g, radii_cells):
    """For each disc (centre in grid units, radius in cells): ``(rows, cols, dist, radius)``, the slices of the window
    of cells round it and the exact distance (cells) from its centre to each cell square of that window;
    discs off the map or not finite are skipped."""
    H, W = shape
    for (gx, gy), rk in zip(np.asarray(centres_g, dtype=np.float64).reshape(-1, 2),
                            np.asarray(radii_cells, dtype=np.float64).reshape(-1), strict=True):
        if not (math.isfinite(gx) and math.isfinite(gy) and math.isfinite(rk)):
            continue
        x0, x1 = max(0, int(math.floor(gx - rk - 0.5))), min(W - 1, int(math.ceil(gx + rk + 0.5)))
        y0, y1 = max(0, int(math.floor(gy - rk - 0.5))), min(H - 1, int(math.ceil(gy + rk + 0.5)))
        if x0 > x1 or y0 > y1:
            continue
        yy, xx = np.mgrid[y0:y1 + 1, x0:x1 + 1]
        dist = np.hypot(np.maximum(np.abs(xx - gx) - 0.5, 0), np.maximum(np.abs(yy - gy) - 0.5, 0))
        yield slice(y0, y1 + 1), slice(x0, x1 + 1), dist, rk


class LocalMap:
    """A known :class:`~ibjps.GridMap` plus a layer of sensed obstacles, with exact clearance queries.

    The sensed layer never changes the static map: clearing a beam only forgets sensed cells.
    """

    def __init__(self, grid: GridMap):
        self.grid = grid
        self.static_blocked = np.ascontiguousarray(grid.blocked, dtype=np.bool_)
        self.sensed = np.zeros(grid.shape, dtype=np.uint8)
        #: when a laser beam last crossed each cell (seen free), seconds; -inf for never
        self.free_t = np.full(grid.shape, -np.inf)
        ox, oy, yaw = grid.origin
        self.tf = np.array([ox, oy, math.cos(yaw), math.sin(yaw), grid.resolution, grid.height], dtype=np.float64)
        self.version = 0  # bumped on every change of the sensed layer
        self._cache = None  # (version, blocked, dist_lb)
        self._static_fields = None  # (blocked, dist_lb) of the known map alone

    # ------------------------------------------------------------------ coordinates
    def to_grid(self, xy) -> np.ndarray:
        """World points (N, 2) -> continuous grid coordinates (N, 2)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        c, s, res, h = self.tf[2], self.tf[3], self.tf[4], self.tf[5]
        du, dv = xy[:, 0] - self.tf[0], xy[:, 1] - self.tf[1]
        return np.stack([(c * du + s * dv) / res - 0.5, h - (-s * du + c * dv) / res - 0.5], axis=1)

    # ------------------------------------------------------------------ sensing
    def mark_points(self, xy) -> int:
        """Mark the cells containing world points ``xy`` as sensed obstacles; returns how many were new."""
        g = self.to_grid(xy)
        g = g[np.isfinite(g).all(axis=1)]
        if g.size == 0:
            return 0
        ix = np.floor(g[:, 0] + 0.5).astype(np.int64)
        iy = np.floor(g[:, 1] + 0.5).astype(np.int64)
        ok = (ix >= 0) & (iy >= 0) & (ix < self.grid.width) & (iy < self.grid.height)
        ix, iy = ix[ok], iy[ok]
        new = (self.sensed[iy, ix] == 0) & ~self.static_blocked[iy, ix]
        count = int(np.count_nonzero(new))
        if count:
            self.sensed[iy[new], ix[new]] = 1
            self.version += 1
        return count

    def update_scan(self, origin_xy, end_xy, hit, t: float = 0.0, surface_tolerance_m: float = 0.0,
                    mark=None) -> int:
        """Integrate one laser scan: beams from ``origin_xy`` to ``end_xy`` (N, 2, world metres); ``hit[i]``
        tells whether beam i ended on an obstacle (False: max range, nothing seen); ``t`` the time of the scan
        (seconds, for :attr:`free_t`). Returns cells changed.

        A hit lies on an obstacle's surface give or take ``surface_tolerance_m`` (the range noise): the cells
        within that distance before the end are neither cleared nor, by this beam, marked, and the cell
        marked is the one ``surface_tolerance_m`` behind the measured point, inside the body (a surface on a
        cell border would otherwise be marked in the free cell in front of it about half the time). ``mark``
        (N,) bool: which hits to mark (default all); the navigator leaves out hits that the known map
        explains or that belong to a tracked moving obstacle."""
        o = np.asarray(origin_xy, dtype=np.float64).reshape(-1, 2)[:1]
        end = np.asarray(end_xy, dtype=np.float64).reshape(-1, 2)
        hit = np.asarray(hit, dtype=np.bool_).reshape(-1)
        if len(hit) != len(end):
            raise ValueError(f"a scan needs one hit flag per beam: {len(end)} beams, {len(hit)} flags")
        ok = np.isfinite(end).all(axis=1) & bool(np.isfinite(o).all())
        end, hit = end[ok], hit[ok]
        do_mark = hit.copy() if mark is None else (np.asarray(mark, dtype=np.bool_).reshape(-1)[ok] & hit)
        inside = behind_surface(o, end, surface_tolerance_m)
        g0 = self.to_grid(o)[0]
        g, gm = self.to_grid(end), self.to_grid(inside)
        changed = _raytrace(self.sensed, self.static_blocked, float(g0[0]), float(g0[1]),
                            np.ascontiguousarray(g[:, 0]), np.ascontiguousarray(g[:, 1]), np.ascontiguousarray(hit),
                            np.ascontiguousarray(gm[:, 0]), np.ascontiguousarray(gm[:, 1]),
                            np.ascontiguousarray(do_mark), float(surface_tolerance_m) / self.grid.resolution,
                            self.free_t, float(t))
        if changed:
            self.version += 1
        return int(changed)

    def static_distance(self, xy, cap_m: float = 1.0) -> np.ndarray:
        """Exact distance (metres, at most ``cap_m``) from world points to the nearest cell of the *known*
        map (or the map edge): a hit within the range noise of it is that wall, not a new obstacle."""
        if self._static_fields is None:
            self._static_fields = self._fields(self.static_blocked)
        blocked, dist = self._static_fields
        g = self.to_grid(xy)
        out = np.zeros(len(g))
        ok = np.isfinite(g).all(axis=1)
        vals = np.empty(int(ok.sum()))
        _clearances(blocked, dist, np.ascontiguousarray(g[ok, 0]), np.ascontiguousarray(g[ok, 1]),
                    float(cap_m) / self.grid.resolution, vals)
        out[ok] = vals * self.grid.resolution
        return out

    def forget_within(self, centres_xy, radii_m, seen_free_only: bool = False) -> None:
        """Forget the sensed cells whose squares come within ``radii_m[k]`` of ``centres_xy[k]`` (cells a
        tracked moving obstacle marked before it was known to move); with ``seen_free_only`` only those a
        beam once saw free (:attr:`free_t`): something moved into them."""
        c = np.asarray(centres_xy, dtype=np.float64).reshape(-1, 2)
        if len(c) == 0:
            return
        r = np.asarray(radii_m, dtype=np.float64).reshape(-1) / self.grid.resolution
        changed = False
        for rows, cols, dist, rk in disc_windows(self.sensed.shape, self.to_grid(c), r):
            near = dist <= rk
            if seen_free_only:
                near &= np.isfinite(self.free_t[rows, cols])
            sub = self.sensed[rows, cols]
            if np.any(sub[near]):
                sub[near] = 0
                changed = True
        if changed:
            self.version += 1

    def forget_sensed(self, centre_xy=None, keep_within_m: float = 0.0) -> None:
        """Forget sensed obstacles (all, or those farther than ``keep_within_m`` from ``centre_xy``)."""
        if centre_xy is None:
            self.sensed[:] = 0
        else:
            g = self.to_grid(centre_xy)[0]
            yy, xx = np.indices(self.sensed.shape)
            far = np.hypot(xx - g[0], yy - g[1]) * self.grid.resolution > keep_within_m
            self.sensed[far] = 0
        self.version += 1

    # ------------------------------------------------------------------ queries
    def arrays(self, exclude: np.ndarray | None = None):
        """``(blocked, dist_lb)``: combined occupancy and the centre-distance lower-bound field (cells).

        ``exclude`` (H, W) bool: sensed cells to leave out (those of tracked moving obstacles, which the DWA
        predicts instead of treating as walls); the result is then computed afresh, not cached."""
        if exclude is not None and np.any(exclude & (self.sensed != 0)):
            return self._fields(self.static_blocked | ((self.sensed != 0) & ~exclude))
        if self._cache is None or self._cache[0] != self.version:
            self._cache = (self.version, *self._fields(self.static_blocked | (self.sensed != 0)))
        return self._cache[1], self._cache[2]

    @staticmethod
    def _fields(blocked: np.ndarray):
        padded = np.pad(~blocked, 1, constant_values=False)
        dist = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
        return np.ascontiguousarray(blocked), np.ascontiguousarray(dist)

    @property
    def blocked(self) -> np.ndarray:
        return self.arrays()[0]

    def as_gridmap(self) -> GridMap:
        """The static map with the sensed obstacles blocked (what a replan plans on)."""
        return self.grid.replace(blocked=self.blocked.copy())

    def clearance(self, xy, cap_m: float = 1e9) -> np.ndarray:
        """Exact distance (metres, at most ``cap_m``) from world points ``xy`` to the nearest blocked cell
        square or the map edge; 0 inside an obstacle."""
        blocked, dist = self.arrays()
        g = self.to_grid(xy)
        out = np.empty(len(g))
        res = self.grid.resolution
        _clearances(blocked, dist, np.ascontiguousarray(g[:, 0]), np.ascontiguousarray(g[:, 1]),
                    float(cap_m) / res, out)
        return out * res
