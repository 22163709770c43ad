"""The any-angle shortest path (ibjps.path.anyangle) against an independent brute force, hand-computed cases,
and as a lower bound for the grid planners."""

from __future__ import annotations

import math
from fractions import Fraction as F

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import ibjps
from ibjps.grid import GridMap
from ibjps.path.anyangle import AnyAngleOracle, any_angle_length, polyline_length, segment_visible
from ibjps.path.los import line_of_sight
from ibjps.planner import Planner
from oracle import optimal_lengths

HALF = F(1, 2)


# ---------------------------------------------------------------------------------------------- brute force
def _blocked_at(blocked, x, y):
    h, w = blocked.shape
    return not (0 <= x < w and 0 <= y < h) or bool(blocked[y, x])


def brute_visible(blocked, p, q):
    """Exact (Fractions), slow, written from the rule only: may the open segment p-q (cell coordinates) be
    travelled? Not if it meets a blocked cell's open square, runs along an edge shared by two blocked cells,
    or passes a grid point whose blocked cells are exactly one diagonal pair. Outside the map is blocked."""
    (px, py), (qx, qy) = (F(v) for v in p), (F(v) for v in q)
    dx, dy = qx - px, qy - py
    if dx == 0 and dy == 0:
        return True
    x0, x1 = math.floor(min(px, qx)) - 1, math.ceil(max(px, qx)) + 1
    y0, y1 = math.floor(min(py, qy)) - 1, math.ceil(max(py, qy)) + 1
    for cy in range(y0, y1 + 1):
        for cx in range(x0, x1 + 1):
            if not _blocked_at(blocked, cx, cy):
                continue
            # open segment t in (0, 1) against the open square (cx +- 1/2) x (cy +- 1/2)
            lo, hi, hit = F(0), F(1), True
            for p0, d, c in ((px, dx, cx), (py, dy, cy)):
                a, b = c - HALF, c + HALF
                if d == 0:
                    if not (a < p0 < b):
                        hit = False
                        break
                else:
                    t1, t2 = sorted(((a - p0) / d, (b - p0) / d))
                    lo, hi = max(lo, t1), min(hi, t2)
            if hit and lo < hi:
                return False
            # along the edge shared with a blocked right / lower neighbour (a transversal crossing of such an
            # edge enters an open square, caught above)
            if dx == 0 and px == cx + HALF and _blocked_at(blocked, cx + 1, cy):
                if max(min(py, qy), cy - HALF) < min(max(py, qy), cy + HALF):
                    return False
            if dy == 0 and py == cy + HALF and _blocked_at(blocked, cx, cy + 1):
                if max(min(px, qx), cx - HALF) < min(max(px, qx), cx + HALF):
                    return False
    for j in range(y0, y1 + 1):
        for i in range(x0, x1 + 1):
            vx, vy = i + HALF, j + HALF  # corner shared by cells (i, j), (i+1, j), (i, j+1), (i+1, j+1)
            a, b = _blocked_at(blocked, i, j), _blocked_at(blocked, i + 1, j + 1)
            c, d = _blocked_at(blocked, i + 1, j), _blocked_at(blocked, i, j + 1)
            if not ((a and b and not c and not d) or (c and d and not a and not b)):
                continue
            cross = (vx - px) * dy - (vy - py) * dx
            dot = (vx - px) * dx + (vy - py) * dy
            if cross == 0 and 0 < dot < dx * dx + dy * dy:
                return False
    return True


def brute_length(blocked, start, goal):
    """Dense visibility graph over ALL grid points plus start and goal, brute_visible edges, scipy Dijkstra."""
    h, w = blocked.shape
    nodes = [(F(start[0]), F(start[1])), (F(goal[0]), F(goal[1]))]
    # every grid point except the pinch points (exactly one diagonal pair blocked), which are not free space
    for j in range(h + 1):
        for i in range(w + 1):
            a, b = _blocked_at(blocked, i - 1, j - 1), _blocked_at(blocked, i, j)
            c, d = _blocked_at(blocked, i, j - 1), _blocked_at(blocked, i - 1, j)
            if not ((a and b and not c and not d) or (c and d and not a and not b)):
                nodes.append((i - HALF, j - HALF))
    rows, cols, wts = [], [], []
    for a in range(len(nodes)):
        for b in range(a + 1, len(nodes)):
            if brute_visible(blocked, nodes[a], nodes[b]):
                rows.append(a)
                cols.append(b)
                wts.append(math.dist(nodes[a], nodes[b]))
    if start == goal:
        return 0.0
    g = csr_matrix((wts, (rows, cols)), shape=(len(nodes), len(nodes)))
    return float(dijkstra(g, directed=False, indices=0)[1])


# ---------------------------------------------------------------------------------------------- strategies
@st.composite
def grid_queries(draw, max_side):
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4, 0.55]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    blocked = rng.random((h, w)) < density
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[0, 0] = False
        free = np.argwhere(~blocked)
    sy, sx = free[draw(st.integers(0, len(free) - 1))]
    gy, gx = free[draw(st.integers(0, len(free) - 1))]
    return blocked, (int(sx), int(sy)), (int(gx), int(gy))


def _check_polyline(blocked, oracle, start, goal):
    length = oracle.length(start, goal)
    path = oracle.path(start, goal)
    if math.isinf(length):
        assert len(path) == 0
        return
    assert tuple(path[0]) == start and tuple(path[-1]) == goal
    assert polyline_length(path) == pytest.approx(length, abs=1e-9)
    for a, b in zip(path[:-1], path[1:], strict=True):
        assert brute_visible(blocked, [F(v).limit_denominator(2) for v in a], [F(v).limit_denominator(2) for v in b])


# ---------------------------------------------------------------------------------------------- (1) brute force
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grid_queries(max_side=7))
def test_matches_dense_brute_force(q):
    blocked, start, goal = q
    oracle = AnyAngleOracle(GridMap(blocked))
    assert oracle.length(start, goal) == pytest.approx(brute_length(blocked, start, goal), abs=1e-9)
    _check_polyline(blocked, oracle, start, goal)


@pytest.mark.parametrize("seed", range(4))
def test_matches_dense_brute_force_10x10(seed):
    rng = np.random.default_rng(1000 + seed)
    blocked = rng.random((10, 10)) < 0.3
    free = [tuple(int(v) for v in c[::-1]) for c in np.argwhere(~blocked)]
    start, goal = free[0], free[-1]
    oracle = AnyAngleOracle(GridMap(blocked))
    assert oracle.length(start, goal) == pytest.approx(brute_length(blocked, start, goal), abs=1e-9)
    _check_polyline(blocked, oracle, start, goal)


@settings(max_examples=200, deadline=None)
@given(grid_queries(max_side=9), st.data())
def test_segment_visibility_matches_brute_force(q, data):
    blocked, _, _ = q
    h, w = blocked.shape
    # doubled coordinates: grid points even, cell centres odd
    pts = st.tuples(st.integers(0, 2 * w), st.integers(0, 2 * h))
    p, r = data.draw(pts), data.draw(pts)
    expected = brute_visible(blocked, (F(p[0] - 1, 2), F(p[1] - 1, 2)), (F(r[0] - 1, 2), F(r[1] - 1, 2)))
    assert segment_visible(blocked, p, r) == expected


def test_line_of_sight_implies_any_angle_visibility():
    rng = np.random.default_rng(7)
    for _ in range(30):
        blocked = rng.random((8, 9)) < 0.3
        free = [tuple(int(v) for v in c[::-1]) for c in np.argwhere(~blocked)]
        grid = GridMap(blocked)
        for _ in range(20):
            a, b = (free[k] for k in rng.integers(0, len(free), 2))
            if line_of_sight(grid, a, b):  # closed squares: stricter than the any-angle rule
                assert segment_visible(blocked, (2 * a[0] + 1, 2 * a[1] + 1), (2 * b[0] + 1, 2 * b[1] + 1))


# ---------------------------------------------------------------------------------------------- (2) by hand
def test_empty_map_is_straight_line():
    grid = GridMap(np.zeros((5, 7), bool))
    assert any_angle_length(grid, (0, 0), (6, 4)) == pytest.approx(math.hypot(6, 4), abs=1e-12)
    assert any_angle_length(grid, (3, 2), (3, 2)) == 0.0


def test_single_block_in_a_row_goes_round_its_corners():
    blocked = np.zeros((3, 5), bool)
    blocked[1, 2] = True  # cell (2, 1): the square [1.5, 2.5] x [0.5, 1.5]
    oracle = AnyAngleOracle(GridMap(blocked))
    # (0, 1) -> corner (1.5, 0.5) -> corner (2.5, 0.5) -> (4, 1), or the mirror image below
    assert oracle.length((0, 1), (4, 1)) == pytest.approx(2 * math.hypot(1.5, 0.5) + 1, abs=1e-12)
    path = oracle.path((0, 1), (4, 1))
    assert len(path) == 4 and abs(path[1][1] - 1) == 0.5 and path[1][0] == 1.5 and path[2][0] == 2.5


def test_single_row_blocked_is_unreachable():
    blocked = np.zeros((1, 5), bool)
    blocked[0, 2] = True
    grid = GridMap(blocked)
    assert math.isinf(any_angle_length(grid, (0, 0), (4, 0)))
    assert AnyAngleOracle(grid).path((0, 0), (4, 0)).shape == (0, 2)


def test_pure_corner_contact_must_be_gone_round():
    blocked = np.zeros((4, 4), bool)
    blocked[1, 1] = blocked[2, 2] = True  # cells (1, 1) and (2, 2) touch only at (1.5, 1.5)
    # the straight line (0, 3) -> (3, 0) passes exactly through that point: the path goes round (2.5, 2.5)
    # (or, symmetrically, (0.5, 0.5))
    length = any_angle_length(GridMap(blocked), (0, 3), (3, 0))
    assert length == pytest.approx(2 * math.sqrt(6.5), abs=1e-12)
    assert length > 3 * math.sqrt(2)


def test_touching_a_convex_corner_is_allowed():
    blocked = np.zeros((3, 4), bool)
    blocked[0, 1] = True  # cell (1, 0); its corner (1.5, 0.5) lies on the line (0, 2) -> (2, 0)
    grid = GridMap(blocked)
    assert any_angle_length(grid, (0, 2), (2, 0)) == pytest.approx(2 * math.sqrt(2), abs=1e-12)
    assert optimal_lengths(blocked, (0, 2))[0, 2] > 2 * math.sqrt(2)  # the grid path may not cut that corner


def test_edges_between_blocked_and_free_but_not_between_two_blocked():
    blocked = np.zeros((3, 4), bool)
    blocked[0, 1] = blocked[1, 1] = True  # cells (1, 0), (1, 1): column x = 1, rows 0-1
    # doubled: the edge X = 4 (x = 1.5) between blocked column 1 and free column 2, Y from 0 to 4
    assert segment_visible(blocked, (4, 0), (4, 4))
    # the edge Y = 2 (y = 0.5) between the two blocked cells (1, 0) and (1, 1), X from 2 to 4
    assert not segment_visible(blocked, (2, 2), (4, 2))
    # the map border between outside (blocked) and a free cell is an ordinary obstacle edge
    assert segment_visible(blocked, (4, 0), (8, 0))
    assert not segment_visible(blocked, (0, 0), (4, 0))  # along the top of blocked cell (1, 0)


def test_too_many_corners_is_a_clear_error():
    blocked = np.zeros((9, 9), bool)
    blocked[1::2, 1::2] = True  # 16 isolated cells, 64 convex corners
    with pytest.raises(ValueError, match="max_corners"):
        AnyAngleOracle(GridMap(blocked), max_corners=63)
    oracle = AnyAngleOracle(GridMap(blocked), max_corners=64)
    assert oracle.n_corners == 64 and oracle.n_edges > 0 and oracle.build_time_s >= 0


def test_blocked_start_raises():
    blocked = np.zeros((3, 3), bool)
    blocked[1, 1] = True
    with pytest.raises(ValueError):
        any_angle_length(GridMap(blocked), (1, 1), (0, 0))


# ---------------------------------------------------------------------------------------------- (3) lower bound
@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grid_queries(max_side=18))
def test_lower_bound_for_grid_planners(q):
    blocked, start, goal = q
    grid = GridMap(blocked)
    aa = AnyAngleOracle(grid).length(start, goal)
    octile = optimal_lengths(blocked, start)[goal[1], goal[0]]
    planner = Planner(grid)
    results = [planner.plan(start, goal, "ibjps"), planner.plan(start, goal, "jps", prune=True)]
    assert math.isinf(aa) == math.isinf(octile)
    for res in results:
        assert res.found == (not math.isinf(aa))
    if math.isinf(aa):
        return
    eps = 1e-9
    assert aa >= math.dist(start, goal) - eps
    assert aa <= octile + eps
    for res in results:
        assert aa <= res.length + eps


def test_bundled_maps_bound_their_default_queries():
    for name in ibjps.maps.names():
        grid = ibjps.maps.bundled(name)
        start, goal = ibjps.maps.default_query(name)
        aa = AnyAngleOracle(grid).length(start, goal)
        assert math.dist(start, goal) <= aa <= ibjps.plan(grid, start, goal, "ibjps").length + 1e-9
