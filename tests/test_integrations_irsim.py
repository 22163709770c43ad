"""ibjps.integrations.irsim: the scan and map conversions, short runs in IR-SIM, and the CLI's bad input."""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("irsim", reason="IR-SIM is not installed (pip install 'ibjps[irsim]')")

from ibjps.integrations import irsim as ib  # noqa: E402

#: a run's limit in simulated seconds for the short runs (each takes a few seconds of wall time)
SHORT_RUN_S = 20.0
MOVING_RUN_S = 8.0


def test_import_of_ibjps_does_not_import_irsim():
    code = "import sys, ibjps, ibjps.integrations.irsim; print('irsim' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert out.stdout.strip() == "False"


def test_scan_conversion_by_hand():
    # robot at (1, 2) facing +y; beams at -90, 0 and +90 degrees from its heading
    scan = {"angle_min": -math.pi / 2, "angle_increment": math.pi / 2, "range_max": 5.0,
            "ranges": np.array([2.0, 5.0, np.inf])}
    origin, end, hit = ib.scan_to_points(scan, (1.0, 2.0, math.pi / 2))
    np.testing.assert_allclose(origin, [[1.0, 2.0]])
    np.testing.assert_allclose(end[0], [3.0, 2.0], atol=1e-12)  # -90 degrees from +y is +x
    np.testing.assert_allclose(end[1], [1.0, 7.0], atol=1e-12)  # range_max: drawn at full length
    assert hit.tolist() == [True, False, False]
    assert np.all(np.isfinite(end))


def test_scan_conversion_with_a_mounting_offset():
    scan = {"angle_min": 0.0, "angle_increment": 0.0, "range_max": 5.0, "ranges": np.array([1.0])}
    origin, end, hit = ib.scan_to_points(scan, (0.0, 0.0, math.pi / 2), lidar_offset=(0.5, 0.0, math.pi / 2))
    np.testing.assert_allclose(origin, [[0.0, 0.5]], atol=1e-12)  # 0.5 m ahead of a robot facing +y
    np.testing.assert_allclose(end, [[-1.0, 0.5]], atol=1e-12)  # pointing -x
    assert hit.tolist() == [True]


def test_irsim_scan_of_a_known_wall():
    env = ib._make_env(ib.resolve_world("open"), 0)
    try:
        robot = env.robot_list[0]
        pose = ib._pose(robot)
        origin, end, hit = ib.scan_to_points(env.get_lidar_scan(), pose, env.get_lidar_offset())
        ahead = len(hit) // 2  # an odd number of beams over a symmetric range: the middle one points ahead
        # the east wall's face is at x = 5.8; the robot faces east at y = 1
        assert hit[ahead]
        np.testing.assert_allclose(end[ahead], [5.8, pose[1]], atol=1e-6)
    finally:
        env.end(0)


def test_rasterise_puts_a_box_in_its_cells():
    import shapely

    box = shapely.box(1.0, 2.0, 1.5, 2.3)
    grid = ib.rasterise([box], 4.0, 4.0, offset_xy=(-1.0, 0.5), resolution=0.1)
    assert grid.shape == (40, 40) and grid.origin == (-1.0, 0.5, 0.0)
    rows, cols = np.nonzero(grid.blocked)
    assert len(rows) == 5 * 3  # the box's faces lie on cell borders: no neighbour cell is blocked
    cx, cy = grid.cell_to_world(cols, rows)
    assert np.all((cx > 1.0) & (cx < 1.5) & (cy > 2.0) & (cy < 2.3))
    back = grid.world_to_cell(cx, cy)
    np.testing.assert_array_equal(back[0], cols)
    np.testing.assert_array_equal(back[1], rows)
    assert grid.blocked[grid.world_to_cell(1.25, 2.15)[::-1]]
    assert not grid.blocked[grid.world_to_cell(1.25, 2.35)[::-1]]


def test_known_map_leaves_unknown_and_moving_obstacles_off():
    env = ib._make_env(ib.resolve_world("hall_wander"), 0)
    try:
        split, _ = ib.split_obstacles(env, ["box_a"])
        assert "box_a" in split.unknown and "box_b" in split.known
        assert len(split.moving) == 6
        grid = ib.known_map(env, 0.1, ["box_a"])
        assert grid.shape == (120, 160)

        def blocked(x, y):
            i, j = grid.world_to_cell(x, y)
            return bool(grid.blocked[j, i])

        assert blocked(5.5, 6.0) and not blocked(5.5, 3.1)  # the first inner wall and its doorway
        assert not blocked(8.0, 6.0) and blocked(12.5, 7.5)  # box_a unknown, box_b known
        walker = env.obstacle_list[[o.name for o in env.obstacle_list].index("walker_1")]
        assert not blocked(*np.ravel(walker.state)[:2])
        with pytest.raises(ValueError, match="not in the world"):
            ib.split_obstacles(env, ["no_such_box"])
    finally:
        env.end(0)


def test_robot_limits_come_from_irsim():
    env = ib._make_env(ib.resolve_world("hall"), 0)
    try:
        robot, params = ib.robot_from_irsim(env.robot_list[0], env.step_time, {"sim_time": 1.5})
    finally:
        env.end(0)
    assert robot.robot_radius == 0.25 and robot.max_vel_x == 1.0 and robot.max_vel_theta == 1.5
    assert robot.acc_lim_x == 1.0 and robot.acc_lim_theta == 3.0
    assert math.isclose(params.controller_frequency, 10.0) and params.sim_time == 1.5
    assert robot.feasible(robot.max_vel_x, robot.max_vel_theta)  # no wheel limit IR-SIM does not have


def test_short_run_in_an_open_room_reaches_the_goal(tmp_path):
    gif = tmp_path / "open.gif"
    run = ib.run_world("open", max_time_s=SHORT_RUN_S, gif=gif)
    assert run.outcome == ib.REACHED, run.reason
    assert run.collision_with == "" and run.min_clearance_m > 0
    assert math.hypot(run.x[-1] - run.goal[0], run.y[-1] - run.goal[1]) < 0.5
    assert run.time_to_goal_s is not None and run.time_to_goal_s < SHORT_RUN_S
    assert len(run.t) == len(run.x) == len(run.v) and run.steps > 0
    summary = run.summary()
    assert summary["outcome"] == "reached" and summary["world"] == "open"
    json.dumps(summary)
    assert gif.stat().st_size > 0
    with pytest.raises(FileExistsError):
        ib.run_world("open", max_time_s=1.0, gif=gif)


def test_run_with_a_moving_obstacle_completes_in_time():
    run = ib.run_world("irsim_dynamic_obstacle", max_time_s=MOVING_RUN_S)
    assert run.outcome in (ib.REACHED, ib.COLLISION, ib.TIMEOUT, ib.ABORTED)
    assert run.t[-1] <= MOVING_RUN_S + 1e-6
    assert run.split.moving and run.split.ignored  # the dashing disc, the unobstructed polyline
    if run.outcome == ib.COLLISION:
        assert run.collision_with in ("static", "moving") and run.robot_at_fault is not None


def _args(**kw):
    base = dict(irsim=None, gif=None, overwrite=False, seed=0, params=None, max_time=None, json=False)
    base.update(kw)
    return argparse.Namespace(**base)


def test_cli_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(SystemExit) as exc:
        ib.main_simulate(_args(irsim=str(tmp_path / "nowhere.yaml")))
    assert "not found" in str(exc.value) and "nowhere.yaml" in str(exc.value)


def test_bad_worlds_and_goals_are_clear_errors(tmp_path):
    no_lidar = tmp_path / "no_lidar.yaml"
    no_lidar.write_text("world: {width: 5, height: 5}\nrobot:\n  - kinematics: {name: 'diff'}\n"
                        "    shape: {name: 'circle', radius: 0.2}\n    state: [1, 1, 0]\n    goal: [4, 4, 0]\n")
    with pytest.raises(ValueError, match="lidar2d"):
        ib.run_world(no_lidar)
    no_robot = tmp_path / "no_robot.yaml"
    no_robot.write_text("world: {width: 5, height: 5}\n")
    with pytest.raises(ValueError, match="no robot"):
        ib.run_world(no_robot)
    with pytest.raises(ValueError, match="inside obstacle box_b"):
        ib.run_world("hall", goal=(12.5, 7.5))
    with pytest.raises(ValueError, match="off the map|outside the world"):
        ib.run_world("open", goal=(7.0, 3.0))
