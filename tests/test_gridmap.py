"""GridMap: cell/world conversions, clearance and inflation (checked against brute force)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ibjps import GridMap


def _random_map(seed=0, shape=(9, 13), share=0.15, **kw) -> GridMap:
    rng = np.random.default_rng(seed)
    return GridMap(rng.random(shape) < share, **kw)


# ---------------------------------------------------------------------------------- world <-> cell
def test_cell_to_world_by_hand_no_yaw():
    g = GridMap(np.zeros((4, 3), bool), resolution=0.5, origin=(-1.0, 2.0, 0.0))
    # top-left cell (row 0): x = -1 + 0.5 * 0.5; y = 2 + (4 - 0.5) * 0.5
    assert g.cell_to_world(0, 0) == pytest.approx((-0.75, 3.75))
    # bottom-left cell (row 3) sits on the origin corner
    assert g.cell_to_world(0, 3) == pytest.approx((-0.75, 2.25))
    assert g.cell_to_world(2, 3) == pytest.approx((0.25, 2.25))


def test_cell_to_world_by_hand_with_yaw():
    # yaw = 90 deg: the map's x axis points along world +y, its y-up axis along world -x
    g = GridMap(np.zeros((4, 3), bool), resolution=0.5, origin=(1.0, 2.0, math.pi / 2))
    # cell (0, 3) is the lower-left cell: u = v = 0.25 -> world (1 - 0.25, 2 + 0.25)
    assert g.cell_to_world(0, 3) == pytest.approx((0.75, 2.25))
    # cell (2, 0): u = 1.25, v = 1.75 -> world (1 - 1.75, 2 + 1.25)
    assert g.cell_to_world(2, 0) == pytest.approx((-0.75, 3.25))
    assert g.world_to_cell(-0.75, 3.25) == (2, 0)


@settings(max_examples=200, deadline=None)
@given(
    w=st.integers(1, 40), h=st.integers(1, 40),
    res=st.sampled_from([0.05, 0.1, 0.5, 1.0, 2.5]),
    ox=st.floats(-1e3, 1e3), oy=st.floats(-1e3, 1e3), yaw=st.floats(-math.pi, math.pi),
    data=st.data(),
)
def test_world_cell_round_trip(w, h, res, ox, oy, yaw, data):
    g = GridMap(np.zeros((h, w), bool), resolution=res, origin=(ox, oy, yaw))
    x = data.draw(st.integers(0, w - 1))
    y = data.draw(st.integers(0, h - 1))
    assert g.world_to_cell(*g.cell_to_world(x, y)) == (x, y)


def test_world_cell_round_trip_arrays():
    rng = np.random.default_rng(1)
    g = GridMap(np.zeros((30, 50), bool), resolution=0.05, origin=(3.0, -7.0, 0.7))
    xs, ys = rng.integers(0, 50, 500), rng.integers(0, 30, 500)
    wx, wy = g.cell_to_world(xs, ys)
    bx, by = g.world_to_cell(wx, wy)
    np.testing.assert_array_equal(bx, xs)
    np.testing.assert_array_equal(by, ys)


def test_points_on_cell_edges():
    # resolution 0.5 (exact in binary), so edges are exact: cells are half-open [k, k+1) * res
    g = GridMap(np.zeros((4, 3), bool), resolution=0.5, origin=(-1.0, 2.0, 0.0))
    assert g.world_to_cell(-1.0, 2.0) == (0, 3)  # lower-left corner of the map
    assert g.world_to_cell(-0.5, 2.0) == (1, 3)  # vertical edge belongs to the cell on its right
    assert g.world_to_cell(-1.0, 2.5) == (0, 2)  # horizontal edge belongs to the cell above it
    assert g.world_to_cell(-1.0 + 1e-12, 2.5 - 1e-12) == (0, 3)
    # the top-right corner is just off the map
    x, y = g.world_to_cell(0.5, 4.0)
    assert (x, y) == (3, -1) and not g.in_bounds(x, y)
    assert g.world_to_cell(-1.01, 2.0) == (-1, 3)


def test_bounds_m():
    g = GridMap(np.zeros((4, 3), bool), resolution=0.5, origin=(-1.0, 2.0, 0.0))
    assert g.bounds_m() == pytest.approx((-1.0, 2.0, 0.5, 4.0))


# ---------------------------------------------------------------------------------- clearance
def _brute_clearance(g: GridMap, border: bool) -> np.ndarray:
    h, w = g.shape
    obstacles = [(x, y) for y in range(h) for x in range(w) if g.blocked[y, x]]
    if border:
        obstacles += [(x, y) for x in range(-1, w + 1) for y in (-1, h)]
        obstacles += [(x, y) for y in range(h) for x in (-1, w)]
    out = np.full(g.shape, np.inf)
    for y in range(h):
        for x in range(w):
            if obstacles:
                out[y, x] = min(math.hypot(x - ox, y - oy) for ox, oy in obstacles)
    return out * g.resolution


@pytest.mark.parametrize("border", [True, False])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_clearance_matches_brute_force(seed, border):
    g = _random_map(seed, resolution=0.25)
    np.testing.assert_allclose(g.clearance(border_is_obstacle=border), _brute_clearance(g, border))


def test_clearance_without_obstacles():
    g = GridMap(np.zeros((5, 8), bool), resolution=0.5)
    ys, xs = np.mgrid[0:5, 0:8]
    expected = np.minimum.reduce([xs + 1, ys + 1, 8 - xs, 5 - ys]) * 0.5
    np.testing.assert_allclose(g.clearance(), expected)
    assert np.isinf(g.clearance(border_is_obstacle=False)).all()


# ---------------------------------------------------------------------------------- inflation
@pytest.mark.parametrize("radius", [0.2, 0.5, 1.0, 1.2, 2.0, 3.3])
@pytest.mark.parametrize("seed", [3, 4])
def test_inflate_matches_brute_force(seed, radius):
    g = _random_map(seed, shape=(11, 14), share=0.08, resolution=0.5, origin=(1.0, 2.0, 0.3), name="r")
    h, w = g.shape
    obstacles = np.argwhere(g.blocked)  # (y, x)
    expected = np.zeros(g.shape, bool)
    for y in range(h):
        for x in range(w):
            d = np.hypot(obstacles[:, 1] - x, obstacles[:, 0] - y).min() * g.resolution
            expected[y, x] = d <= radius + 1e-9
    out = g.inflate(radius)
    np.testing.assert_array_equal(out.blocked, expected)
    assert (out.resolution, out.origin) == (g.resolution, g.origin)
    assert out.blocked[g.blocked].all()  # inflation only grows obstacles


def test_inflate_inclusive_radius_on_unit_grid():
    blocked = np.zeros((5, 5), bool)
    blocked[2, 2] = True
    out = GridMap(blocked).inflate(1.0)
    expected = np.zeros((5, 5), bool)
    expected[2, 1:4] = expected[1:4, 2] = True  # 4-neighbours at exactly 1.0, diagonals (1.41) not
    np.testing.assert_array_equal(out.blocked, expected)


def test_inflate_zero_is_noop():
    g = _random_map(5, resolution=0.05, origin=(1.0, -2.0, 0.5), name="z")
    out = g.inflate(0)
    np.testing.assert_array_equal(out.blocked, g.blocked)
    assert (out.resolution, out.origin, out.name) == (g.resolution, g.origin, g.name)


def test_inflate_no_obstacles_and_bad_radius():
    g = GridMap(np.zeros((3, 4), bool))
    assert not g.inflate(2.0).blocked.any()  # the map edge is not an obstacle for inflation
    for bad in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="radius"):
            g.inflate(bad)
