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
    # the obstacle moved away: a beam now passes through its cell and clears it
    lm.update_scan(origin, np.array([[9.6, 5.5]]), [False], t=2.0)
    assert lm.sensed.sum() == 0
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
