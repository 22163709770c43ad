"""ibjps.smooth: Bezier corners (Eq. 6) that never touch an obstacle, with the reported numbers checked.

The collision checks here are independent of ibjps: dense point sampling at 0.01 cell plus an exact
rational-arithmetic segment / closed-square test between consecutive polyline points.
"""

from __future__ import annotations

import math
from fractions import Fraction as F
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ibjps
from ibjps import GridMap, SmoothPath, smooth
from ibjps.path.metrics import path_length, turning_points


# ----------------------------------------------------------------- independent checks
def float_segment_touches_blocked(blocked, a, b) -> bool:
    """Exact: does the segment a-b (float cell coordinates) touch a blocked cell's closed square or leave
    the map ([-1/2, W-1/2] x [-1/2, H-1/2])? Floats are converted exactly to fractions (Liang-Barsky)."""
    h, w = blocked.shape
    ax, ay, bx, by = (F(float(v)) for v in (a[0], a[1], b[0], b[1]))
    half = F(1, 2)
    for p in (ax, bx):
        if p < -half or p > w - half:
            return True
    for p in (ay, by):
        if p < -half or p > h - half:
            return True
    dx, dy = bx - ax, by - ay
    x0, x1 = math.ceil(min(ax, bx) - half), math.floor(max(ax, bx) + half)
    y0, y1 = math.ceil(min(ay, by) - half), math.floor(max(ay, by) + half)
    for cy in range(max(y0, 0), min(y1, h - 1) + 1):
        for cx in range(max(x0, 0), min(x1, w - 1) + 1):
            if not blocked[cy, cx]:
                continue
            lo, hi = F(0), F(1)
            ok = True
            for p0, d, c in ((ax, dx, cx), (ay, dy, cy)):
                qmin, qmax = c - half, c + half
                if d == 0:
                    if not (qmin <= p0 <= qmax):
                        ok = False
                        break
                else:
                    t1, t2 = (qmin - p0) / d, (qmax - p0) / d
                    if t1 > t2:
                        t1, t2 = t2, t1
                    lo, hi = max(lo, t1), min(hi, t2)
            if ok and lo <= hi:
                return True
    return False


def sampled_touches_blocked(blocked, xy, step=0.01) -> bool:
    """Dense sampling at <= ``step`` cell; a point on a cell boundary counts for every cell it touches."""
    h, w = blocked.shape
    pts = [xy[:1]]
    for a, b in zip(xy[:-1], xy[1:], strict=True):
        n = max(1, math.ceil(np.hypot(*(b - a)) / step))
        pts.append(a + np.linspace(0, 1, n + 1)[1:, None] * (b - a))
    p = np.concatenate(pts)
    for fx in (np.floor, np.ceil):
        for fy in (np.floor, np.ceil):
            cx = (fx(p[:, 0] + 0.5) if fx is np.floor else fx(p[:, 0] - 0.5)).astype(np.int64)
            cy = (fy(p[:, 1] + 0.5) if fy is np.floor else fy(p[:, 1] - 0.5)).astype(np.int64)
            if np.any((cx < 0) | (cx >= w) | (cy < 0) | (cy >= h)):
                return True
            if blocked[cy, cx].any():
                return True
    return False


def assert_free(blocked, sp: SmoothPath):
    xy = np.asarray(sp.cells_xy)
    assert not sampled_touches_blocked(blocked, xy)
    for a, b in zip(xy[:-1], xy[1:], strict=True):
        assert not float_segment_touches_blocked(blocked, a, b), (a, b)


def assert_properties(grid, waypoints, sp: SmoothPath):
    w = np.asarray(waypoints)
    # start and goal exactly
    assert np.array_equal(sp.cells_xy[0], w[0]) and np.array_equal(sp.cells_xy[-1], w[-1])
    assert np.allclose(sp.points[0], grid.cell_to_world(*w[0]), atol=0, rtol=0)
    assert np.allclose(sp.points[-1], grid.cell_to_world(*w[-1]), atol=0, rtol=0)
    # lengths: not longer than the input, not shorter than the straight line
    before = path_length(w) * grid.resolution
    direct = float(np.hypot(*(w[-1] - w[0]))) * grid.resolution
    assert direct - 1e-9 <= sp.length_m <= before + 1e-9
    # every turning point is either smoothed or kept
    assert sp.corners_smoothed + sp.corners_kept == turning_points(w)
    assert sp.curve_points == int(np.asarray(sp.on_curve).sum())
    assert len(sp.points) == len(sp.cells_xy) == len(sp.heading) == len(sp.curvature)
    assert np.all(sp.curvature[~sp.on_curve & np.isfinite(sp.curvature)] == 0)


# ----------------------------------------------------------------- random maps
def random_case(rng, size_lo=6, size_hi=24):
    w, h = int(rng.integers(size_lo, size_hi)), int(rng.integers(size_lo, size_hi))
    blocked = rng.random((h, w)) < rng.uniform(0.05, 0.4)
    res = float(rng.choice([0.05, 0.25, 1.0]))
    grid = GridMap(blocked, resolution=res, origin=(float(rng.uniform(-5, 5)), float(rng.uniform(-5, 5)), 0.0))
    free = np.argwhere(~blocked)
    if len(free) < 2:
        return None
    i, j = rng.choice(len(free), 2, replace=False)
    (sy, sx), (gy, gx) = free[i], free[j]
    return grid, (int(sx), int(sy)), (int(gx), int(gy))


def check_case(grid, start, goal, algorithm, radius_cells=0.0, **opts):
    check = grid
    radius_m = None
    if radius_cells:
        radius_m = radius_cells * grid.resolution
        check = grid.inflate(radius_m)
        if check.blocked[start[1], start[0]] or check.blocked[goal[1], goal[0]]:
            return 0
    r = ibjps.plan(check, start, goal, algorithm=algorithm)
    if not r.found:
        return 0
    sp = smooth(r, grid, robot_radius_m=radius_m, **opts)
    assert_free(check.blocked, sp)
    assert_properties(grid, r.waypoints, sp)
    return 1


def test_deterministic_random_maps():
    rng = np.random.default_rng(20240611)
    done = maps = 0
    while maps < 1000:
        case = random_case(rng)
        if case is None:
            continue
        maps += 1
        grid, s, g = case
        for algorithm in ("ibjps", "jps"):
            done += check_case(grid, s, g, algorithm)
        if maps % 4 == 0:  # a quarter with a robot radius, against the inflated map
            done += check_case(grid, s, g, "ibjps", radius_cells=float(rng.choice([0.7, 1.0, 1.5])))
    assert done > 1000


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), algorithm=st.sampled_from(["ibjps", "jps"]),
       max_fraction=st.floats(0.05, 0.5), max_cut_m=st.floats(0.05, 10.0), shrink_steps=st.integers(0, 8),
       points_per_curve=st.integers(3, 31), radius_cells=st.sampled_from([0.0, 0.0, 1.0, 1.5]))
def test_property_never_touches_obstacles(seed, algorithm, max_fraction, max_cut_m, shrink_steps,
                                          points_per_curve, radius_cells):
    rng = np.random.default_rng(seed)
    case = random_case(rng)
    if case is None:
        return
    grid, s, g = case
    check_case(grid, s, g, algorithm, radius_cells=radius_cells, max_fraction=max_fraction,
               max_cut_m=max_cut_m * grid.resolution, shrink_steps=shrink_steps,
               points_per_curve=points_per_curve)


#: a valid I-BJPS path on this map raised "the smoothed polyline touches a blocked cell" at 0.05 m/cell: the
#: cut is capped in metres, so at a fine resolution a curve spans many cells and the chords between its
#: output samples cut the inner corner the continuous curve clears (copied from
#: ../shared/data/regressions so the test runs without the shared folder)
REGRESSION_MAP = Path(__file__).parent / "data" / "smooth-touch-res0.05.map"


@pytest.mark.parametrize("res", [0.05, 1.0])
def test_regression_fine_resolution_chords(res):
    grid = GridMap(ibjps.load_map(REGRESSION_MAP).blocked, resolution=res)
    r = ibjps.plan(grid, (0, 31), (34, 3), algorithm="ibjps")
    assert r.found
    assert r.waypoints.tolist() == [[0, 31], [7, 31], [5, 12], [7, 3], [18, 4], [34, 3]]
    sp = ibjps.smooth(r, grid)
    assert_free(grid.blocked, sp)
    assert_properties(grid, r.waypoints, sp)
    assert sp.corners_smoothed == 4 and sp.corners_kept == 0


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), res=st.floats(0.01, 2.0),
       ox=st.floats(-100, 100), oy=st.floats(-100, 100), yaw=st.floats(-math.pi, math.pi),
       radius_cells=st.sampled_from([0.0, 0.0, 1.0]))
def test_property_any_resolution_and_origin(seed, res, ox, oy, yaw, radius_cells):
    """Default options (the cut capped at 2 m whatever the resolution) on maps placed anywhere, rotated
    too: smoothing a valid path never raises and never touches a blocked cell, and the world points are
    the cell points placed by the map's origin."""
    rng = np.random.default_rng(seed)
    w, h = int(rng.integers(8, 40)), int(rng.integers(8, 40))
    blocked = rng.random((h, w)) < rng.uniform(0.05, 0.35)
    free = np.argwhere(~blocked)
    if len(free) < 2:
        return
    grid = GridMap(blocked, resolution=res, origin=(ox, oy, yaw))
    i, j = rng.choice(len(free), 2, replace=False)
    (sy, sx), (gy, gx) = free[i], free[j]
    check_case(grid, (int(sx), int(sy)), (int(gx), int(gy)), "ibjps", radius_cells=radius_cells)
    r = ibjps.plan(grid, (int(sx), int(sy)), (int(gx), int(gy)), algorithm="ibjps")
    if r.found:
        sp = smooth(r, grid)
        wx, wy = grid.cell_to_world(sp.cells_xy[:, 0], sp.cells_xy[:, 1])
        assert np.allclose(sp.points, np.column_stack([wx, wy]), rtol=0, atol=1e-9 * max(1.0, abs(ox), abs(oy)))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), res=st.floats(0.01, 2.0), yaw=st.floats(-math.pi, math.pi),
       points_per_curve=st.integers(3, 31))
def test_property_obstacles_in_the_bend(seed, res, yaw, points_per_curve):
    """One corner with blocked cells scattered around it (none touching the two legs, so the path is
    valid). The shrink loop then often accepts a curve that only just clears an obstacle inside the bend,
    which is where the chords between output samples can touch what the continuous curve clears; the
    pre-fix code raised on about 1 in 20 of these at fine resolutions."""
    rng = np.random.default_rng(seed)
    n = 48
    wps = rng.integers(0, n, (3, 2))
    if np.array_equal(wps[0], wps[1]) or np.array_equal(wps[1], wps[2]):
        return
    blocked = np.zeros((n, n), dtype=bool)
    spread = rng.uniform(1, 10)
    for x, y in wps[1] + np.round(rng.normal(0, spread, (int(rng.integers(1, 40)), 2))).astype(int):
        if not (0 <= x < n and 0 <= y < n):
            continue
        one = np.zeros_like(blocked)
        one[y, x] = True
        if not any(float_segment_touches_blocked(one, a, b) for a, b in ((wps[0], wps[1]), (wps[1], wps[2]))):
            blocked[y, x] = True
    grid = GridMap(blocked, resolution=res, origin=(3.0, -7.0, yaw))
    sp = smooth(wps, grid, points_per_curve=points_per_curve)
    assert_free(blocked, sp)
    assert_properties(grid, wps, sp)


@pytest.mark.parametrize("name", ["complex30", "complex50", "complex80"])
def test_bundled_maps(name):
    grid = ibjps.maps.bundled(name)
    r = ibjps.plan(grid, *ibjps.maps.default_query(name), algorithm="ibjps")
    sp = ibjps.smooth(r, grid)
    assert_free(grid.blocked, sp)
    assert_properties(grid, r.waypoints, sp)
    assert sp.corners_kept == 0 and sp.corners_smoothed == r.turning_points
    assert sp.length_m < r.length_m


# ----------------------------------------------------------------- geometry of one corner
def open_grid(w=20, h=20, res=1.0):
    return GridMap(np.zeros((h, w), dtype=bool), resolution=res)


def test_curve_meets_endpoints_and_is_tangent():
    grid = open_grid(res=0.5)
    wps = np.array([[2, 15], [10, 15], [16, 5]])  # east, then north-east-ish in the world
    sp = smooth(wps, grid, points_per_curve=21)
    assert sp.corners_smoothed == 1 and sp.corners_kept == 0
    a, p1, c = sp.controls[0].reshape(3, 2)
    assert np.array_equal(p1, wps[1])
    p0, p2 = wps[0].astype(float), wps[2].astype(float)
    # A on P0P1, C on P1P2, both at the same distance L from P1 (here limited by max_cut_m = 2 m = 4 cells)
    la, lc = np.hypot(*(p1 - a)), np.hypot(*(c - p1))
    assert la == pytest.approx(4.0) and lc == pytest.approx(4.0)
    for q, u, v in ((a, p0, p1), (c, p1, p2)):
        assert abs((v - u)[0] * (q - u)[1] - (v - u)[1] * (q - u)[0]) < 1e-9
    on = np.flatnonzero(sp.on_curve)
    assert np.allclose(sp.cells_xy[on[0]], a) and np.allclose(sp.cells_xy[on[-1]], c)
    # tangency: B'(0) || P1 - A and B'(1) || C - P1, seen as the world heading at A and C
    def world_dir(u, v):
        (ux, uy), (vx, vy) = grid.cell_to_world(*u), grid.cell_to_world(*v)
        return math.atan2(vy - uy, vx - ux)
    assert sp.heading[on[0]] == pytest.approx(world_dir(a, p1))
    assert sp.heading[on[-1]] == pytest.approx(world_dir(p1, c))
    # and the first/last chords of the curve point that way too (to within the sampling)
    d0 = sp.cells_xy[on[1]] - sp.cells_xy[on[0]]
    assert abs(math.atan2(d0[1], d0[0]) - math.atan2(*(p1 - a)[::-1])) < 0.1


@pytest.mark.parametrize("turn", ["left", "right"])
def test_right_angle_curvature(turn):
    # symmetric right-angle corner with cut L: B'(1/2) = L(u + v), B'' = 2L(v - u), so
    # kappa(1/2) = |B' x B''| / |B'|^3 = 4 L^2 / (2 sqrt(2) L^3) = sqrt(2) / L (the maximum, by symmetry),
    # and kappa(0) = kappa(1) = |2L u x 2L(v - u)| / (2L)^3 = 1 / (2L).
    res = 0.5
    grid = open_grid(res=res)
    end = (10, 2) if turn == "left" else (10, 18)  # cell y falls = world north: east then north is a left turn
    wps = np.array([[2, 10], [10, 10], end])
    L_m = 1.5
    sp = smooth(wps, grid, max_cut_m=L_m, points_per_curve=21)
    assert sp.corners_smoothed == 1
    on = np.flatnonzero(sp.on_curve)
    k = sp.curvature[on]
    sign = 1.0 if turn == "left" else -1.0
    assert np.all(np.sign(k) == sign)
    assert sp.max_curvature == pytest.approx(math.sqrt(2) / L_m)
    assert k[10] == pytest.approx(sign * math.sqrt(2) / L_m)  # t = 1/2
    assert k[0] == pytest.approx(sign / (2 * L_m)) and k[-1] == pytest.approx(sign / (2 * L_m))
    # too tight only below the curve's own minimum radius L / sqrt(2)
    r_min = L_m / math.sqrt(2)
    assert not smooth(wps, grid, max_cut_m=L_m, min_turn_radius_m=0.99 * r_min).too_tight
    assert smooth(wps, grid, max_cut_m=L_m, min_turn_radius_m=1.01 * r_min).too_tight
    tight = smooth(wps, grid, max_cut_m=L_m, v_max=1.0, w_max=0.5)  # r_min = 2 m > 1.06 m
    assert tight.too_tight and tight.min_turn_radius_m == pytest.approx(2.0)
    assert smooth(wps, grid).min_turn_radius_m is None and not smooth(wps, grid).too_tight


def test_squeezed_corner_kept_sharp_or_shrunk():
    blocked = np.zeros((10, 10), dtype=bool)
    blocked[4, 4] = True  # the cell inside the corner at (5, 5)
    grid = GridMap(blocked)
    wps = np.array([[1, 5], [5, 5], [5, 1]])
    # L = 2: B(1/2) = (4.5, 4.5) is exactly the corner of cell (4, 4): a touch, so it must be refused
    sharp = smooth(wps, grid, shrink_steps=0)
    assert sharp.corners_smoothed == 0 and sharp.corners_kept == 1
    assert np.isinf(sharp.curvature).sum() == 1 and sharp.max_curvature == 0
    assert smooth(wps, grid, shrink_steps=0, min_turn_radius_m=0.1).too_tight
    assert_free(blocked, sharp)
    shrunk = smooth(wps, grid)
    assert shrunk.corners_smoothed == 1
    assert np.allclose(shrunk.controls[0], [4, 5, 5, 5, 5, 4])  # L halved once
    assert_free(blocked, shrunk)
    # a one-cell corridor around the corner: the same, and the curve stays inside the corridor
    blocked2 = np.ones((9, 9), dtype=bool)
    blocked2[5, 1:6] = False
    blocked2[1:6, 5] = False
    g2 = GridMap(blocked2)
    corridor = np.array([[1, 5], [5, 5], [5, 1]])
    assert smooth(corridor, g2, shrink_steps=0).corners_kept == 1
    sp = smooth(corridor, g2)
    assert sp.corners_smoothed == 1 and np.allclose(sp.controls[0], [4, 5, 5, 5, 5, 4])
    assert_free(blocked2, sp)


def test_heading_world_frame():
    grid = open_grid(res=0.25)
    east = smooth(np.array([[2, 5], [12, 5]]), grid)
    assert np.allclose(east.heading, 0.0) and np.all(east.curvature == 0)
    north = smooth(np.array([[5, 15], [5, 3]]), grid)  # row index falls = world y grows
    assert np.allclose(north.heading, math.pi / 2)
    assert east.length_m == pytest.approx(10 * 0.25) and north.length_m == pytest.approx(12 * 0.25)
    # spacing on straight parts <= spacing_m (default resolution / 2)
    steps = np.hypot(*np.diff(east.points, axis=0).T)
    assert steps.max() <= 0.125 + 1e-12


def test_collinear_and_trivial_inputs():
    grid = open_grid()
    sp = smooth(np.array([[1, 1], [3, 1], [3, 1], [6, 1], [9, 1]]), grid)
    assert sp.corners_smoothed == sp.corners_kept == 0 and sp.curve_points == 0
    assert len(sp.waypoints) == 5
    one = smooth(np.array([[4, 4]]), grid)
    assert len(one.points) == 1 and one.length_m == 0


def test_errors():
    grid = open_grid()
    wps = np.array([[1, 1], [5, 1], [5, 5]])
    with pytest.raises(ValueError):
        smooth(wps, grid, max_fraction=0.6)
    with pytest.raises(ValueError):
        smooth(wps, grid, shrink_steps=-1)
    with pytest.raises(ValueError):
        smooth(np.empty((0, 2)), grid)
    blocked = np.zeros((10, 10), dtype=bool)
    blocked[3, 3] = True
    with pytest.raises(ValueError, match="not collision-free"):
        smooth(np.array([[1, 3], [6, 3]]), GridMap(blocked))
    with pytest.raises(ValueError, match="inflated"):
        smooth(np.array([[1, 2], [6, 2]]), GridMap(blocked), robot_radius_m=1.0)


def test_figure(tmp_path):
    from ibjps.viz.smoothing import draw_smoothing, save_smoothing_png

    grid = ibjps.maps.bundled("complex30")
    r = ibjps.plan(grid, *ibjps.maps.default_query("complex30"), algorithm="ibjps")
    sp = ibjps.smooth(r, grid)
    out = save_smoothing_png(grid, r, sp, tmp_path / "smooth.png")
    assert out.exists() and out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ax = draw_smoothing(grid, r, sp)
    assert len(ax.lines) >= 3
