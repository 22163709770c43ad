"""Exact clearance, segment clearance, laser ray tracing and radius-aware pruning, against brute force."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import ibjps
from ibjps.local import LocalMap
from ibjps.local.costmap import prune_with_clearance, segment_clearance


def brute_clearance(blocked, gx, gy):
    """Distance (cells) from a point in grid units to the nearest blocked square or the map's outside."""
    H, W = blocked.shape
    edge = min(gx + 0.5, W - 0.5 - gx, gy + 0.5, H - 0.5 - gy)
    if edge <= 0:
        return 0.0
    ys, xs = np.nonzero(blocked)
    if len(xs) == 0:
        return edge
    dx = np.maximum(np.abs(gx - xs) - 0.5, 0)
    dy = np.maximum(np.abs(gy - ys) - 0.5, 0)
    return min(edge, float(np.min(np.hypot(dx, dy))))


grids = st.integers(0, 10_000).map(lambda s: np.random.default_rng(s).random((12, 15)) < 0.2)


@settings(max_examples=60, deadline=None)
@given(grids, st.integers(0, 10_000), st.sampled_from([1.0, 0.1]))
def test_point_clearance_is_exact(blocked, seed, res):
    lm = LocalMap(ibjps.GridMap(blocked, resolution=res, origin=(1.0, -2.0, 0.3)))
    rng = np.random.default_rng(seed)
    g = rng.uniform([-1, -1], [15, 12], size=(40, 2))
    # world points of those grid coordinates (inverse of LocalMap.to_grid)
    c, s = math.cos(0.3), math.sin(0.3)
    u, v = (g[:, 0] + 0.5) * res, (12 - g[:, 1] - 0.5) * res
    xy = np.stack([1.0 + c * u - s * v, -2.0 + s * u + c * v], axis=1)
    assert np.allclose(lm.to_grid(xy), g)
    got = lm.clearance(xy, cap_m=100.0)
    want = np.array([brute_clearance(blocked, *p) for p in g]) * res
    assert np.allclose(got, want, atol=1e-9)
    capped = lm.clearance(xy, cap_m=0.7 * res)
    assert np.allclose(capped, np.minimum(want, 0.7 * res), atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(grids, st.integers(0, 10_000))
def test_segment_clearance_is_the_minimum_along_the_segment(blocked, seed):
    rng = np.random.default_rng(seed)
    lm = LocalMap(ibjps.GridMap(blocked))
    b, _ = lm.arrays()
    for _ in range(10):
        a, e = rng.uniform([-0.4, -0.4], [14.4, 11.4], size=(2, 2))
        got = segment_clearance(b, a[0], a[1], e[0], e[1], 50.0)
        ts = np.linspace(0, 1, 801)
        dense = min(brute_clearance(blocked, *(a + t * (e - a))) for t in ts)
        # exact minimum: never above the sampled one, and the sampling misses little of it
        assert got <= dense + 1e-9
        assert got >= dense - np.hypot(*(e - a)) / 800 - 1e-9


def test_scan_marks_hits_and_clears_what_beams_cross():
    grid = ibjps.GridMap(np.zeros((10, 10), bool))
    lm = LocalMap(grid)
    origin = np.array([[2.5, 5.5]])
    end = np.array([[7.5, 5.5], [2.5, 9.2]])
    assert lm.update_scan(origin, end, [True, False], t=1.0) == 1
    cell = grid.world_to_cell(7.5, 5.5)
    assert lm.sensed[cell[1], cell[0]] == 1 and lm.sensed.sum() == 1
    mid = grid.world_to_cell(5.0, 5.5)
    assert lm.free_t[mid[1], mid[0]] == 1.0          # seen free on the way
    # a beam without a return clears nothing: it may be a missing return from the obstacle itself
    lm.update_scan(origin, np.array([[9.6, 5.5]]), [False], t=2.0)
    assert lm.sensed.sum() == 1
    # the obstacle moved away: a beam now passes through its cell to a hit beyond and clears it
    lm.update_scan(origin, np.array([[9.6, 5.5]]), [True], t=3.0)
    assert lm.sensed[cell[1], cell[0]] == 0
    # a static map cell is never marked as sensed (it is blocked anyway)
    lm2 = LocalMap(ibjps.GridMap(np.eye(10, dtype=bool)))
    wall = lm2.grid.cell_to_world(1, 1)
    lm2.update_scan(np.array([[0.5, 9.5]]), np.array([wall]), [True], t=0.0)
    assert lm2.sensed.sum() == 0


def test_blocked_and_replanning_map_include_sensed_cells():
    lm = LocalMap(ibjps.GridMap(np.zeros((5, 5), bool)))
    lm.mark_points([[2.5, 2.5], [100.0, 100.0], [float("nan"), 1.0]])  # off-map and NaN points are ignored
    assert lm.blocked.sum() == 1 and lm.as_gridmap().blocked[2, 2]
    lm.forget_sensed()
    assert lm.blocked.sum() == 0


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_radius_pruning_keeps_the_clearance_and_never_lengthens(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((20, 20)) < 0.2
    blocked[0, 0] = blocked[19, 19] = False
    grid = ibjps.GridMap(blocked)
    res = ibjps.plan(grid, (0, 0), (19, 19), "jps")
    if not res.found:
        return
    from ibjps.path.metrics import dense_cells, path_length

    cells = dense_cells(res.waypoints).astype(np.int64)
    pruned = prune_with_clearance(blocked, cells, 0.3)
    assert path_length(pruned) <= path_length(cells) + 1e-9
    b = LocalMap(grid).arrays()[0]
    for p, q in zip(pruned[:-1], pruned[1:], strict=True):
        seg = segment_clearance(b, float(p[0]), float(p[1]), float(q[0]), float(q[1]), 1.0)
        # every kept segment clears 0.3 (a single step of the dense path clears half a cell by itself)
        assert seg >= 0.3 - 1e-9


def _noisy_hits_on_a_face(rng, face_x, n=400, sigma=0.02, origin=(1.0, 2.5)):
    """Beams from ``origin`` onto the vertical face x = ``face_x`` (y 1.2-3.8 m): exact surface ranges plus
    Gaussian range noise, as a real lidar reports them."""
    ang = rng.uniform(-0.6, 0.6, n)
    dist = (face_x - origin[0]) / np.cos(ang) + rng.normal(0.0, sigma, n)
    end = np.stack([origin[0] + dist * np.cos(ang), origin[1] + dist * np.sin(ang)], axis=1)
    return np.array([origin]), end[(end[:, 1] > 1.2) & (end[:, 1] < 3.8)]


def test_noisy_hits_on_a_known_wall_are_that_wall():
    # 0.1 m cells, a known wall from x = 3.0 m: its surface lies on a cell border, and about half of the
    # noisy hits fall in the free cell in front of it
    b = np.zeros((50, 50), bool)
    b[:, 30:] = True
    lm = LocalMap(ibjps.GridMap(b, resolution=0.1))
    _, end = _noisy_hits_on_a_face(np.random.default_rng(1), 3.0)
    cells = np.floor(lm.to_grid(end) + 0.5).astype(int)
    in_front = ~b[cells[:, 1], cells[:, 0]]
    assert 0.3 < in_front.mean() < 0.7  # the case to handle is there
    assert np.all(lm.static_distance(end, cap_m=1.0) <= 0.08)  # 4 sigma


def test_an_unknown_box_is_marked_behind_its_surface_and_not_cleared_by_short_beams():
    grid = ibjps.GridMap(np.zeros((50, 50), bool), resolution=0.1)
    box = np.zeros((50, 50), bool)
    box[10:40, 30:35] = True  # the true box, x 3.0-3.5 m, y 1-4 m: not on the known map
    rng = np.random.default_rng(2)
    for tol, expect_clean in ((0.08, True), (0.0, False)):
        lm = LocalMap(grid)
        for k in range(20):
            origin, end = _noisy_hits_on_a_face(rng, 3.0, n=200)
            lm.update_scan(origin, end, np.ones(len(end), bool), t=0.05 * k, surface_tolerance_m=tol)
        marked = lm.sensed != 0
        outside = marked & ~box
        if expect_clean:
            # every marked cell is a box cell, and the face's cells stay marked scan after scan
            assert not outside.any()
            assert marked[14:36, 30].mean() > 0.9
        else:
            # without the tolerance the free cells in front of the face are marked and cleared in turn
            assert outside.any() or marked[14:36, 30].mean() < 0.9


def test_forget_within_clears_only_the_cells_near_the_given_discs():
    lm = LocalMap(ibjps.GridMap(np.zeros((20, 20), bool), resolution=0.1))
    lm.mark_points([[0.55, 0.55], [1.55, 1.55]])
    v = lm.version
    lm.forget_within([(0.55, 0.55)], [0.1])
    assert lm.sensed.sum() == 1 and lm.version > v
    c = lm.grid.world_to_cell(1.55, 1.55)
    assert lm.sensed[c[1], c[0]] == 1
