"""Second-order Bezier smoothing of the turning points of a grid path (the paper's Sec. 3.3, Eq. 6).

Every turning point ``P1`` (with neighbours ``P0`` and ``P2`` on the path) is replaced by the quadratic
Bezier ``B(t) = (1-t)^2 A + 2t(1-t) P1 + t^2 C`` where ``A`` lies on ``P0P1`` and ``C`` on ``P1P2``, both at
the cut distance ``L`` from ``P1``. ``L`` is at most ``max_fraction`` (<= 0.5) of each adjacent segment, so
neighbouring curves never overlap, and at most ``max_cut_m``.

Collision guarantee. All geometry is done in cell-centre coordinates (cell ``(x, y)`` is the closed square
``[x-0.5, x+0.5] x [y-0.5, y+0.5]``). A curve is split into pieces of at most 0.1 cell of control-polygon
length; each piece is again a quadratic Bezier and lies inside the triangle of its own three control
points, and every triangle is tested exactly (separating axes, with a tiny tolerance that only makes the
test stricter) against the closed squares of the blocked cells and of everything off the map. So the
*continuous* curve, and every chord between its samples, is free. The straight parts are tested the same
way (a segment is a degenerate triangle). The output joins ``points_per_curve`` samples of each curve by
chords, which cut across the inside of the bend; so a curve is accepted only when those chords are free as
well, and the final output polyline is tested once more. A curve that does not fit is shrunk (``L``
halved, up to ``shrink_steps`` times); if none fits the corner stays sharp.
See ``docs/smoothing.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ibjps.path.metrics import path_length

__all__ = ["SmoothPath", "smooth"]

#: tolerance (cells) by which blocked squares are grown in the exact tests: points on a cell boundary
#: touch both cells, and float rounding can only make the test reject, never accept.
_EPS = 1e-9
#: the curve pieces tested as triangles are at most this long (cells, control-polygon length)
_CHECK_SPACING = 0.1


@njit(cache=True)
def _tri_hits_square(t, cx, cy, eps):
    """Whether the triangle ``t`` ((3, 2), may be degenerate) touches the closed square of cell (cx, cy)
    grown by ``eps`` (separating axis test: the square's two axes, then the three edge normals)."""
    lo = 0.5 + eps
    xmin = min(t[0, 0], t[1, 0], t[2, 0])
    xmax = max(t[0, 0], t[1, 0], t[2, 0])
    ymin = min(t[0, 1], t[1, 1], t[2, 1])
    ymax = max(t[0, 1], t[1, 1], t[2, 1])
    if xmax < cx - lo or xmin > cx + lo or ymax < cy - lo or ymin > cy + lo:
        return False
    for i in range(3):
        j = (i + 1) % 3
        nx = -(t[j, 1] - t[i, 1])
        ny = t[j, 0] - t[i, 0]
        norm = math.hypot(nx, ny)
        if norm == 0.0:
            continue
        nx /= norm
        ny /= norm
        p0 = t[0, 0] * nx + t[0, 1] * ny
        p1 = t[1, 0] * nx + t[1, 1] * ny
        p2 = t[2, 0] * nx + t[2, 1] * ny
        tmin = min(p0, p1, p2)
        tmax = max(p0, p1, p2)
        c = cx * nx + cy * ny
        r = 0.5 * (abs(nx) + abs(ny)) + eps
        if tmax < c - r or tmin > c + r:
            return False
    return True


@njit(cache=True)
def _tris_blocked(blocked, tris, eps):
    """Index of the first triangle of ``tris`` ((n, 3, 2), cell coordinates) touching a blocked cell or
    leaving the map, or -1 when all are free."""
    h, w = blocked.shape
    for k in range(tris.shape[0]):
        t = tris[k]
        xmin = min(t[0, 0], t[1, 0], t[2, 0])
        xmax = max(t[0, 0], t[1, 0], t[2, 0])
        ymin = min(t[0, 1], t[1, 1], t[2, 1])
        ymax = max(t[0, 1], t[1, 1], t[2, 1])
        # cells whose grown closed squares meet the bounding box
        x0 = int(math.ceil(xmin - 0.5 - eps))
        x1 = int(math.floor(xmax + 0.5 + eps))
        y0 = int(math.ceil(ymin - 0.5 - eps))
        y1 = int(math.floor(ymax + 0.5 + eps))
        for cy in range(y0, y1 + 1):
            for cx in range(x0, x1 + 1):
                if 0 <= cx < w and 0 <= cy < h and not blocked[cy, cx]:
                    continue
                if _tri_hits_square(t, float(cx), float(cy), eps):
                    return k
    return -1


def _segments_as_tris(pts: np.ndarray) -> np.ndarray:
    """The consecutive segments of a polyline as degenerate triangles (n-1, 3, 2)."""
    a, b = pts[:-1], pts[1:]
    return np.stack([a, b, b], axis=1)


def _bezier(a, p, c, t):
    t = np.asarray(t, dtype=float)[:, None]
    return (1 - t) ** 2 * a + 2 * t * (1 - t) * p + t**2 * c


def _curve_free(blocked, a, p, c, n_out) -> bool:
    """Exact test of the continuous quadratic Bezier (a, p, c) in cell coordinates (module docstring), and
    of the ``n_out - 1`` chords between its output samples."""
    polygon = float(np.hypot(*(p - a)) + np.hypot(*(c - p)))
    n = max(1, math.ceil(polygon / _CHECK_SPACING))
    ts = np.linspace(0.0, 1.0, n + 1)
    t0, t1 = ts[:-1], ts[1:]
    b0 = _bezier(a, p, c, t0)
    b1 = _bezier(a, p, c, t1)
    # control point of the piece [t0, t1]: B(t0) + (t1 - t0)/2 * B'(t0)
    d0 = 2 * (1 - t0)[:, None] * (p - a) + 2 * t0[:, None] * (c - p)
    q = b0 + 0.5 * (t1 - t0)[:, None] * d0
    tris = np.stack([b0, q, b1], axis=1)
    # The chords between the output samples lie on the inner side of the arc, outside the triangles above.
    # Their sagitta grows with the curve's size in cells, and the cut is capped in metres (max_cut_m), so on
    # a fine grid a curve is many cells long and a chord can touch an inner corner that the arc clears.
    # The samples are computed exactly as smooth() emits them (B(0) = A and B(1) = C bit for bit).
    chords = _segments_as_tris(_bezier(a, p, c, np.linspace(0.0, 1.0, n_out)))
    return _tris_blocked(blocked, np.ascontiguousarray(np.concatenate([tris, chords])), _EPS) < 0


@dataclass(frozen=True, eq=False)
class SmoothPath:
    """A smoothed path: a dense polyline with heading and curvature per point.

    ``points`` are world metres (ROS frame, y up), ``cells_xy`` the same points in cell-centre coordinates
    (cell ``(x, y)`` centred on ``(x, y)``, row 0 at the top). ``heading`` (rad) and signed ``curvature``
    (1/m, positive = turning left / counter-clockwise in the world frame) are per point; curvature is 0 on
    straight parts, analytic on the Bezier curves, and ``+-inf`` at a corner that was kept sharp.
    """

    points: np.ndarray
    cells_xy: np.ndarray
    heading: np.ndarray
    curvature: np.ndarray
    #: Euclidean length of the polyline ``points`` (metres).
    length_m: float
    #: the largest |curvature| on the curves (1/m; 0 without curves; sharp corners are not counted).
    max_curvature: float
    corners_smoothed: int
    corners_kept: int
    #: number of output points that lie on a Bezier curve (curve end points A and C included; an end point
    #: shared by two adjacent curves counted once). Table 2's "curve smoothing points" column counts the
    #: fitted corners instead, which is ``corners_smoothed``.
    curve_points: int
    min_turn_radius_m: float | None
    #: a curve is tighter than ``min_turn_radius_m`` or a corner was kept sharp (False without a radius).
    too_tight: bool
    #: the input cells (K, 2).
    waypoints: np.ndarray
    #: (N,) bool: the point lies on a Bezier curve (these are drawn black in the figures).
    on_curve: np.ndarray
    #: (M, 6) float cell coordinates of the control points of each smoothed corner, one row
    #: [Ax, Ay, P1x, P1y, Cx, Cy] per curve, in path order.
    controls: np.ndarray

    def __post_init__(self):
        for name in ("points", "cells_xy", "heading", "curvature", "waypoints", "on_curve", "controls"):
            arr = np.array(getattr(self, name), copy=True)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


def _clean_corners(w: np.ndarray) -> np.ndarray:
    """Drop repeated and collinear (same direction) waypoints; returns the remaining points as floats."""
    keep = [w[0]]
    for p in w[1:]:
        if np.array_equal(p, keep[-1]):
            continue
        if len(keep) >= 2:
            d0 = keep[-1] - keep[-2]
            d1 = p - keep[-1]
            if d0[0] * d1[1] - d0[1] * d1[0] == 0 and d0 @ d1 > 0:
                keep[-1] = p
                continue
        keep.append(p)
    return np.array(keep, dtype=float)


def smooth(path_or_result, grid, *, max_fraction: float = 0.5, max_cut_m: float = 2.0,
           shrink_steps: int = 6, points_per_curve: int = 20, spacing_m: float | None = None,
           robot_radius_m: float | None = None, min_turn_radius_m: float | None = None,
           v_max: float | None = None, w_max: float | None = None) -> SmoothPath:
    """Replace every turning point of a grid path by a collision-free second-order Bezier curve (Eq. 6).

    Parameters
    ----------
    path_or_result : PlanResult or (K, 2) array of cells
        The path (its ``waypoints`` for a PlanResult), pruned or not, start and goal included.
    grid : GridMap
    max_fraction : float
        Cut distance ``L`` at most this fraction of *each* adjacent segment; in (0, 0.5].
    max_cut_m : float
        Cut distance at most this many metres.
    shrink_steps : int
        A colliding curve is retried with ``L`` halved up to this many times before the corner stays sharp.
    points_per_curve : int
        Output points per curve, its end points A and C included (>= 3).
    spacing_m : float
        Largest spacing of output points on straight parts (metres, default ``grid.resolution / 2``).
    robot_radius_m : float
        Check against ``grid.inflate(robot_radius_m)`` instead of ``grid``.
    min_turn_radius_m, (v_max, w_max) : float
        Minimum turning radius (metres), or the speed limits giving ``r_min = v_max / w_max``; only used
        for ``too_tight``.

    Raises ``ValueError`` for bad options, an empty path (no path found), or an input path whose straight
    segments already touch a blocked cell of the (inflated) map.
    """
    # ---------------------------------------------------------------- options
    if not (0.0 < float(max_fraction) <= 0.5):
        raise ValueError(f"max_fraction must be in (0, 0.5], got {max_fraction!r}")
    if not (math.isfinite(max_cut_m) and max_cut_m > 0):
        raise ValueError(f"max_cut_m must be a positive number of metres, got {max_cut_m!r}")
    if int(shrink_steps) != shrink_steps or shrink_steps < 0:
        raise ValueError(f"shrink_steps must be a non-negative integer, got {shrink_steps!r}")
    if int(points_per_curve) != points_per_curve or points_per_curve < 3:
        raise ValueError(f"points_per_curve must be an integer >= 3, got {points_per_curve!r}")
    res = grid.resolution
    spacing = res / 2 if spacing_m is None else float(spacing_m)
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"spacing_m must be a positive number of metres, got {spacing_m!r}")
    if min_turn_radius_m is None and (v_max is not None or w_max is not None):
        if v_max is None or w_max is None or not (v_max > 0 and w_max > 0):
            raise ValueError("v_max and w_max must both be given and positive")
        min_turn_radius_m = float(v_max) / float(w_max)
    if min_turn_radius_m is not None and not (min_turn_radius_m >= 0):
        raise ValueError(f"min_turn_radius_m must be >= 0, got {min_turn_radius_m!r}")

    waypoints = getattr(path_or_result, "waypoints", path_or_result)
    w = np.asarray(waypoints)
    if w.size == 0:
        raise ValueError("empty path (was a path found?)")
    if w.ndim != 2 or w.shape[1] != 2 or not np.all(w == np.round(w)):
        raise ValueError(f"the path must be a (K, 2) array of integer cells, got shape {w.shape}")
    w = w.astype(np.int64)
    check = grid if not robot_radius_m else grid.inflate(robot_radius_m)
    blocked = np.ascontiguousarray(check.blocked)

    pts = _clean_corners(w)
    if len(pts) >= 2:
        bad = _tris_blocked(blocked, np.ascontiguousarray(_segments_as_tris(pts)), _EPS)
    else:
        bad = _tris_blocked(blocked, np.ascontiguousarray(np.stack([pts, pts, pts], axis=1)), _EPS)
    if bad >= 0:
        raise ValueError(
            f"the input path is not collision-free on the {'inflated ' if robot_radius_m else ''}map: segment "
            f"{pts[bad].astype(int).tolist()} -> {pts[min(bad + 1, len(pts) - 1)].astype(int).tolist()}")

    # ---------------------------------------------------------------- corners
    seg_len = np.hypot(*np.diff(pts, axis=0).T) if len(pts) >= 2 else np.empty(0)
    max_cut = max_cut_m / res
    corners = []  # per interior point: None (sharp) or the cut distance L used
    kept = 0
    for i in range(1, len(pts) - 1):
        p0, p1, p2 = pts[i - 1], pts[i], pts[i + 1]
        u = (p1 - p0) / seg_len[i - 1]
        v = (p2 - p1) / seg_len[i]
        if abs(u[0] * v[1] - u[1] * v[0]) < 1e-12:  # a reversal: the curve would degenerate
            corners.append(None)
            kept += 1
            continue
        cut = min(max_fraction * seg_len[i - 1], max_fraction * seg_len[i], max_cut)
        chosen = None
        for _ in range(int(shrink_steps) + 1):
            if _curve_free(blocked, p1 - cut * u, p1, p1 + cut * v, int(points_per_curve)):
                chosen = (p1 - cut * u, p1, p1 + cut * v)
                break
            cut /= 2
        if chosen is None:
            kept += 1
        corners.append(chosen)

    # ---------------------------------------------------------------- dense polyline (cell coords)
    out_xy, out_curve, out_kind = [pts[0][None]], [np.zeros(1, bool)], [np.zeros(1)]
    curve_par = []  # (index range start, controls, ts) for curvature/heading
    controls = []
    cursor = pts[0]
    n_out = 1

    def straight_to(q, kind_end=0.0):
        nonlocal cursor, n_out
        d = float(np.hypot(*(q - cursor))) * res
        if d == 0.0:
            return
        n = max(1, math.ceil(d / spacing - 1e-9))
        t = np.linspace(0, 1, n + 1)[1:, None]
        seg = cursor + t * (q - cursor)
        seg[-1] = q
        out_xy.append(seg)
        out_curve.append(np.zeros(n, bool))
        kind = np.zeros(n)
        kind[-1] = kind_end
        out_kind.append(kind)
        cursor = q
        n_out += n

    for i in range(1, len(pts) - 1):
        c = corners[i - 1]
        if c is None:
            straight_to(pts[i], kind_end=1.0)  # 1 marks a sharp corner point
            continue
        a, p, cc = c
        straight_to(a)
        out_curve[-1] = out_curve[-1].copy()
        out_curve[-1][-1] = True  # A itself is on the curve
        ts = np.linspace(0, 1, points_per_curve)
        out_xy.append(_bezier(a, p, cc, ts[1:]))
        out_curve.append(np.ones(points_per_curve - 1, bool))
        out_kind.append(np.zeros(points_per_curve - 1))
        curve_par.append((n_out - 1, a, p, cc, ts))
        controls.append(np.concatenate([a, p, cc]))
        cursor = cc
        n_out += points_per_curve - 1
    if len(pts) >= 2:
        straight_to(pts[-1])
    xy = np.concatenate(out_xy)
    on_curve = np.concatenate(out_curve)
    sharp = np.concatenate(out_kind) == 1.0
    xy[0] = pts[0]
    xy[-1] = pts[-1]

    # final exact check of what is handed out (the curves were tested as continuous curves already)
    if len(xy) >= 2 and _tris_blocked(blocked, np.ascontiguousarray(_segments_as_tris(xy)), _EPS) >= 0:
        raise RuntimeError("internal error: the smoothed polyline touches a blocked cell")

    # ---------------------------------------------------------------- world frame, heading, curvature
    wx, wy = grid.cell_to_world(xy[:, 0], xy[:, 1])
    world = np.column_stack([np.atleast_1d(wx), np.atleast_1d(wy)])
    n = len(world)
    heading = np.zeros(n)
    curvature = np.zeros(n)
    if n >= 2:
        d = np.diff(world, axis=0)
        seg_heading = np.arctan2(d[:, 1], d[:, 0])
        heading[:-1] = seg_heading
        heading[-1] = seg_heading[-1]

    def to_world(q):
        x, y = grid.cell_to_world(q[0], q[1])
        return np.array([x, y])

    max_k = 0.0
    for start, a, p, cc, ts in curve_par:
        aw, pw, cw = to_world(a), to_world(p), to_world(cc)
        tt = ts[:, None]
        d1 = 2 * (1 - tt) * (pw - aw) + 2 * tt * (cw - pw)
        d2 = 2 * (aw - 2 * pw + cw)
        speed = np.hypot(d1[:, 0], d1[:, 1])
        k = (d1[:, 0] * d2[1] - d1[:, 1] * d2[0]) / speed**3
        idx = slice(start, start + len(ts))
        heading[idx] = np.arctan2(d1[:, 1], d1[:, 0])
        curvature[idx] = k
        max_k = max(max_k, float(np.abs(k).max()))
    if sharp.any():
        idx = np.flatnonzero(sharp)
        d_in = world[idx] - world[idx - 1]
        d_out = world[idx + 1] - world[idx]
        cross = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
        curvature[idx] = np.where(cross >= 0, np.inf, -np.inf)

    too_tight = False
    if min_turn_radius_m is not None:
        too_tight = kept > 0 or (max_k > 0 and 1.0 / max_k < min_turn_radius_m)
    length_m = path_length(world)
    return SmoothPath(
        points=world, cells_xy=xy, heading=heading, curvature=curvature, length_m=length_m,
        max_curvature=max_k, corners_smoothed=len(curve_par), corners_kept=kept,
        curve_points=int(on_curve.sum()),
        min_turn_radius_m=None if min_turn_radius_m is None else float(min_turn_radius_m),
        too_tight=bool(too_tight), waypoints=w,
        on_curve=on_curve, controls=np.array(controls, dtype=float).reshape(-1, 6))
