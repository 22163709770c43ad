"""The ROS node's pure parts (no ROS install needed): parameters, the make_plan answer, tolerance, scans."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ibjps
from ibjps.ros.node import NodeParams, nearest_free_cell, path_headings, plan_between, scan_to_world, split_params


def _grid():
    blocked = np.zeros((10, 12), bool)
    blocked[2:10, 6] = True  # a wall with a gap in rows 0..1
    blocked[4:7, 9:12] = True
    return ibjps.GridMap(blocked, resolution=0.5, origin=(-2.0, 1.0, 0.0))


def test_split_params_separates_node_and_planner_names():
    node, robot, params = split_params({"global_frame": "world", "odom_frames": "odom", "max_vel_x": 0.7,
                                        "controller_frequency": 10.0, "laser_x": 0.2})
    assert node.global_frame == "world" and node.odom_frames == ("odom",) and node.laser_x == 0.2
    assert robot.max_vel_x == 0.7 and params.controller_frequency == 10.0
    node, robot, params = split_params(None)
    assert node == NodeParams() and params.controller_frequency == 20.0  # move_base's default
    with pytest.raises(ValueError, match="unknown parameter.*max_vel_xx"):
        split_params({"max_vel_xx": 1.0})
    with pytest.raises(ValueError, match="free_thresh"):
        split_params({"free_thresh": 0.9})
    with pytest.raises(ValueError, match="unknown must be"):
        split_params({"unknown": "maybe"})


def test_plan_between_is_the_library_plan_smoothed():
    g = _grid()
    s, t = (1, 8), (10, 8)
    ans = plan_between(g, g.cell_to_world(*s), g.cell_to_world(*t))
    want = ibjps.smooth(ibjps.plan(g, s, t, algorithm="ibjps"), g)
    assert ans.reason == "" and ans.start == s and ans.goal == t
    np.testing.assert_array_equal(ans.points, want.points)
    np.testing.assert_array_equal(ans.heading, want.heading)


def test_plan_between_tolerance_and_reasons():
    g = _grid()
    start = g.cell_to_world(1, 8)
    in_wall = g.cell_to_world(6, 8)
    assert "obstacle" in plan_between(g, start, in_wall).reason
    ans = plan_between(g, start, in_wall, tolerance_m=0.5)
    assert ans.reason == "" and ans.goal in ((5, 8), (7, 8))
    assert ans.goal == (5, 8)  # of the two at 0.5 m, the lower column (ties: row-major)
    off = (100.0, 2.0)
    assert "off the map" in plan_between(g, start, off).reason
    assert "not a finite point" in plan_between(g, (math.nan, 1.0), in_wall).reason
    # an enclosed region: unreachable; with a tolerance the nearest *reachable* free cell is taken
    blocked = g.blocked.copy()
    blocked[0:2, 6] = True  # close the gap: the right half is cut off
    closed = g.replace(blocked=blocked)
    right = closed.cell_to_world(8, 8)
    assert "unreachable" in plan_between(closed, start, right).reason
    ans = plan_between(closed, start, right, tolerance_m=1.6)
    assert ans.reason == "" and ans.goal == (5, 8)


def test_nearest_free_cell():
    g = _grid()
    assert nearest_free_cell(g, *g.cell_to_world(3, 3)) == (3, 3)
    assert nearest_free_cell(g, *g.cell_to_world(6, 5)) is None
    assert nearest_free_cell(g, *g.cell_to_world(6, 5), tolerance_m=0.5) == (5, 5)
    assert nearest_free_cell(g, *g.cell_to_world(6, 5), tolerance_m=0.49) is None
    assert nearest_free_cell(g, math.inf, 0.0, 10.0) is None
    x0, y0, _, _ = g.bounds_m()
    assert nearest_free_cell(g, x0 - 0.3, y0 + 0.25, tolerance_m=0.6) == (0, 9)  # just off the map


def test_scan_to_world():
    pose = (1.0, 2.0, math.pi / 2)
    ranges = [1.0, math.inf, math.nan, 0.01, 5.0, 2.0]
    origin, end, hit = scan_to_world(pose, ranges, -0.5, 0.25, 0.05, 5.0, laser=(0.1, 0.0, 0.0))
    np.testing.assert_allclose(origin, [1.0, 2.1])
    assert hit.tolist() == [True, False, False, True]  # inf and >= range_max: no hit; NaN, < range_min dropped
    th = math.pi / 2 + np.array([-0.5, -0.25, 0.5, 0.75])
    r = np.array([1.0, 5.0, 5.0, 2.0])
    np.testing.assert_allclose(end, np.column_stack([1.0 + r * np.cos(th), 2.1 + r * np.sin(th)]), atol=1e-12)
    assert scan_to_world(pose, [math.nan], 0.0, 0.1, 0.05, 5.0) is None
    assert scan_to_world((math.nan, 0.0, 0.0), [1.0], 0.0, 0.1, 0.05, 5.0) is None


def test_path_headings():
    assert path_headings([[0, 0], [1, 0], [1, 1]]).tolist() == pytest.approx([0.0, math.pi / 2, math.pi / 2])
    assert path_headings([[0, 0]]).tolist() == [0.0]
    assert path_headings(np.empty((0, 2))).size == 0
