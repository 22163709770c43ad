"""OccupancyGrid <-> GridMap: thresholds, row order, origin and yaw, checked against hand-made maps (no ROS
install needed)."""

from __future__ import annotations

import math
from types import SimpleNamespace as NS

import numpy as np
import pytest

import ibjps
from ibjps.grid.formats import load_rosmap, save_rosmap
from ibjps.ros.occupancy import (
    grid_from_msg,
    grid_from_occupancy,
    occupancy_from_grid,
    quaternion_from_yaw,
    to_msg,
    yaw_from_quaternion,
)


def _msg(width, height, resolution, origin, data, quaternion=None):
    """An OccupancyGrid-shaped object (what rospy and rosbags messages look like)."""
    q = quaternion if quaternion is not None else quaternion_from_yaw(origin[2])
    pose = NS(position=NS(x=origin[0], y=origin[1], z=0.0), orientation=NS(x=q[0], y=q[1], z=q[2], w=q[3]))
    return NS(header=NS(frame_id="map"), info=NS(width=width, height=height, resolution=resolution, origin=pose),
              data=data)


def _empty_msg():
    pose = NS(position=NS(x=0.0, y=0.0, z=0.0), orientation=NS(x=0.0, y=0.0, z=0.0, w=0.0))
    return NS(header=NS(frame_id=""), info=NS(width=0, height=0, resolution=0.0, origin=pose), data=[])


def test_threshold_rule_with_map_server_defaults():
    values = list(range(-1, 101)) + [-128, -2, 101, 127]
    g = grid_from_occupancy(len(values), 1, 1.0, (0, 0, 0), values, unknown="free")
    free = {v for v, b, u in zip(values, g.blocked[0], g.unknown[0], strict=True) if not b and not u}
    occupied = {v for v, b, u in zip(values, g.blocked[0], g.unknown[0], strict=True) if b}
    unknown = {v for v, u in zip(values, g.unknown[0], strict=True) if u}
    assert free == set(range(0, 20))
    assert occupied == set(range(65, 101))
    assert unknown == set(range(20, 65)) | {-1, -128, -2, 101, 127}
    blocked = grid_from_occupancy(len(values), 1, 1.0, (0, 0, 0), values)  # unknown blocked by default
    assert blocked.blocked[0].tolist() == [not (0 <= v <= 19) for v in values]


def test_custom_thresholds():
    g = grid_from_occupancy(6, 1, 1.0, (0, 0, 0), [0, 29, 30, 49, 50, 100], occupied_thresh=0.5, free_thresh=0.3,
                            unknown="free")
    assert g.blocked[0].tolist() == [False, False, False, False, True, True]
    assert g.unknown[0].tolist() == [False, False, True, True, False, False]
    with pytest.raises(ValueError, match="free_thresh < occupied_thresh"):
        grid_from_occupancy(1, 1, 1.0, (0, 0, 0), [0], occupied_thresh=0.2, free_thresh=0.3)


def test_row_order_ros_row_zero_is_the_bottom():
    # ROS data, row 0 first (the bottom row of the world): an obstacle at ROS cell (i=2, j=0)
    w, h = 4, 3
    data = np.zeros(w * h, dtype=np.int8)
    data[0 * w + 2] = 100
    g = grid_from_occupancy(w, h, 0.5, (-1.0, 2.0, 0.0), data)
    assert g.blocked.sum() == 1
    assert g.blocked[h - 1, 2]  # our row 0 is the top, so ROS row 0 is our last row
    assert g.cell_to_world(2, h - 1) == pytest.approx((-1.0 + 2.5 * 0.5, 2.0 + 0.5 * 0.5))


@pytest.mark.parametrize("yaw", [0.0, 0.3, math.pi / 2, -2.0])
def test_every_cell_lands_at_its_hand_computed_world_centre(yaw):
    rng = np.random.default_rng(7)
    w, h, res, ox, oy = 7, 5, 0.25, 3.0, -1.5
    data = rng.choice(np.array([0, 100, -1], dtype=np.int8), size=w * h)
    g = grid_from_msg(_msg(w, h, res, (ox, oy, yaw), tuple(int(v) for v in data)))
    c, s = math.cos(yaw), math.sin(yaw)
    for j in range(h):
        for i in range(w):
            u, v = (i + 0.5) * res, (j + 0.5) * res  # ROS cell (i, j) centre in the map frame
            wx, wy = ox + c * u - s * v, oy + s * u + c * v
            cell = g.world_to_cell(wx, wy)
            assert g.cell_to_world(*cell) == pytest.approx((wx, wy))
            assert bool(g.blocked[cell[1], cell[0]]) == (data[j * w + i] != 0)


def test_plan_on_a_hand_made_occupancy_grid_lands_at_the_right_world_points():
    # 5 x 4 cells of 0.5 m, origin (10, 20): a wall along ROS column 2 with one gap in the top ROS row (j=3).
    #   j=3  . . . . .
    #   j=2  . . # . .
    #   j=1  . . # . .
    #   j=0  . . # . .
    w, h, res, ox, oy = 5, 4, 0.5, 10.0, 20.0
    data = [0] * (w * h)
    for j in range(3):
        data[j * w + 2] = 100
    g = grid_from_occupancy(w, h, res, (ox, oy, 0.0), data)
    start = g.world_to_cell(ox + 0.25, oy + 0.25)  # centre of ROS cell (0, 0)
    goal = g.world_to_cell(ox + 4 * res + 0.25, oy + 0.25)  # centre of ROS cell (4, 0)
    res_plan = ibjps.plan(g, start, goal, algorithm="astar", prune=False)
    assert res_plan.found
    world = [g.cell_to_world(x, y) for x, y in res_plan.cells()]
    # the path must climb to the gap: through the centre of ROS cell (2, 3) = (11.25, 21.75) m
    assert (11.25, 21.75) in [(round(x, 9), round(y, 9)) for x, y in world]
    assert world[0] == pytest.approx((10.25, 20.25)) and world[-1] == pytest.approx((12.25, 20.25))
    for x, y in world:  # never on the wall: x in [11.0, 11.5) for y below 21.5
        assert not (11.0 <= x < 11.5 and y < 21.5)


def test_round_trip_fields_and_message():
    grid = ibjps.maps.bundled("complex50").replace(origin=(-3.5, 1.25, 0.4), resolution=0.05)
    f = occupancy_from_grid(grid)
    assert (f.width, f.height, f.resolution) == (grid.width, grid.height, 0.05)
    assert f.data.dtype == np.int8 and f.data.size == grid.n_cells
    assert np.array_equal(f.data.reshape(f.height, f.width)[::-1] == 100, grid.blocked)
    back = grid_from_occupancy(f.width, f.height, f.resolution, f.origin, f.data)
    assert np.array_equal(back.blocked, grid.blocked) and back.origin == grid.origin
    msg = to_msg(grid, _empty_msg(), frame_id="map")
    assert msg.header.frame_id == "map" and isinstance(msg.data, list)
    again = grid_from_msg(msg)
    assert np.array_equal(again.blocked, grid.blocked)
    assert again.origin == pytest.approx(grid.origin)
    assert again.cell_to_world(3, 4) == pytest.approx(grid.cell_to_world(3, 4))


def test_unknown_cells_round_trip_and_match_map_server_yaml(tmp_path):
    blocked = np.zeros((3, 4), bool)
    blocked[0, 1] = True
    unknown = np.zeros((3, 4), bool)
    unknown[2, 3] = True
    grid = ibjps.GridMap(blocked | unknown, resolution=0.5, origin=(1.0, -2.0, 0.0), unknown=unknown)
    f = occupancy_from_grid(grid)
    rows = f.data.reshape(3, 4)
    assert rows[2, 1] == 100 and rows[0, 3] == -1 and (rows == 0).sum() == 10
    via_msg = grid_from_occupancy(4, 3, 0.5, grid.origin, f.data)
    save_rosmap(grid, tmp_path / "m.yaml")
    via_yaml = load_rosmap(tmp_path / "m.yaml")
    for g in (via_msg, via_yaml):
        assert np.array_equal(g.blocked, grid.blocked) and np.array_equal(g.unknown, unknown)
        assert g.cell_to_world(1, 0) == pytest.approx(grid.cell_to_world(1, 0))
    free = grid_from_occupancy(4, 3, 0.5, grid.origin, f.data, unknown="free")
    assert free.blocked.sum() == 1 and free.unknown[2, 3]


@pytest.mark.parametrize("data", [b"\x00\x64\xff\x00", bytearray(b"\x00\x64\xff\x00"),
                                  np.array([0, 100, -1, 0], np.int8), (0, 100, -1, 0)])
def test_data_types_accepted(data):
    g = grid_from_occupancy(2, 2, 1.0, (0, 0, 0), data)
    assert g.blocked.tolist() == [[True, False], [False, True]]  # ROS row 1 = [-1, 0] on top


@pytest.mark.parametrize("width, height, data, match", [
    (3, 2, [0] * 5, "5 values but width x height = 3 x 2 = 6"),
    (3, 2, [0] * 7, "7 values"),
    (0, 2, [], "empty"),
    (2, -1, [], "empty"),
    (100000, 100000, [], "exceeds"),
    (2, 1, [0.5, 1.0], "integers"),
    ("a", 1, [0], "integers"),
])
def test_malformed_fields_raise_value_error(width, height, data, match):
    with pytest.raises(ValueError, match=match):
        grid_from_occupancy(width, height, 1.0, (0, 0, 0), data)


def test_malformed_messages_raise_value_error():
    with pytest.raises(ValueError, match="resolution"):
        grid_from_msg(_msg(1, 1, 0.0, (0, 0, 0), [0]))
    with pytest.raises(ValueError, match="resolution"):
        grid_from_msg(_msg(1, 1, float("nan"), (0, 0, 0), [0]))
    with pytest.raises(ValueError, match="origin"):
        grid_from_msg(_msg(1, 1, 1.0, (float("nan"), 0, 0), [0], quaternion=(0, 0, 0, 1)))
    with pytest.raises(ValueError, match="quaternion"):
        grid_from_msg(_msg(1, 1, 1.0, (0, 0, 0), [0], quaternion=(0, 0, float("nan"), 1)))
    with pytest.raises(ValueError, match="not an OccupancyGrid"):
        grid_from_msg(NS(data=[0]))
    with pytest.raises(ValueError, match="max_cells"):
        grid_from_occupancy(2, 2, 1.0, (0, 0, 0), [0] * 4, max_cells=0)
    with pytest.raises(ValueError, match="exceeds"):
        grid_from_occupancy(2, 2, 1.0, (0, 0, 0), [0] * 4, max_cells=3)


def test_quaternions():
    for yaw in (0.0, 0.5, -3.0, math.pi / 2):
        assert yaw_from_quaternion(*quaternion_from_yaw(yaw)) == pytest.approx(yaw)
    assert yaw_from_quaternion(0, 0, 0, 0) == 0.0  # an unset orientation: no rotation
    assert yaw_from_quaternion(0, 0, 2 * math.sin(0.25), 2 * math.cos(0.25)) == pytest.approx(0.5)  # not unit


def test_float32_resolution_reads_as_the_intended_decimal():
    # info.resolution is a float32 on the wire: 0.05 arrives as 0.05000000074505806
    wire = float(np.float32(0.05))
    assert wire != 0.05
    g = grid_from_msg(_msg(2, 2, wire, (1.0, 2.0, 0.0), [0, 0, 0, 0]))
    assert g.resolution == 0.05
    assert g.cell_to_world(1, 0) == ibjps.GridMap(np.zeros((2, 2), bool), 0.05, (1.0, 2.0, 0.0)).cell_to_world(1, 0)
