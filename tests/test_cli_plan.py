"""``ibjps plan``: text and JSON metrics, defaults on bundled maps, options, --plot, --world, exit codes."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import ibjps
from clihelp import assert_user_error, run
from ibjps import cli, maps

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def table(out: str) -> dict[str, str]:
    rows = {}
    for line in out.splitlines():
        key, sep, value = line.partition(":")
        if sep:
            rows[key.strip()] = value.strip()
    return rows


@pytest.fixture
def walled_map(tmp_path):
    """A MovingAI map whose right half is cut off by a wall."""
    path = tmp_path / "walled.map"
    rows = ["...#....", "...#....", "...#....", "...#...."]
    path.write_text("type octile\nheight 4\nwidth 8\nmap\n" + "\n".join(r.replace("#", "@") for r in rows) + "\n")
    return path


@pytest.fixture
def ros_map(tmp_path):
    """complex30 as a ROS map: 0.5 m/cell, origin (-3, 2)."""
    grid = maps.bundled("complex30").replace(resolution=0.5, origin=(-3.0, 2.0, 0.0))
    path = tmp_path / "c30.yaml"
    ibjps.save_map(grid, path)
    return path


def test_plan_is_registered_with_help(capsys):
    assert "plan" in cli.COMMANDS
    code, out, _ = run(capsys, "plan", "--help")
    assert code == 0
    for option in ("--start", "--goal", "--world", "--algorithm", "--heuristic", "--weight", "--prune",
                   "--no-prune", "--corner-cutting", "--meet", "--json", "--plot"):
        assert option in out
    assert "unreachable" in out and "1" in out  # the exit codes are documented


# ----------------------------------------------------------------------------- text and JSON
def test_text_on_a_bundled_map_uses_the_default_query(capsys):
    code, out, err = run(capsys, "plan", "complex50", "--algorithm", "jps")
    assert code == 0, err
    start, goal = maps.default_query("complex50")
    expected = ibjps.plan(maps.bundled("complex50"), start, goal, "jps")
    rows = table(out)
    assert rows["found"] == "yes"
    assert rows["start"].startswith(f"({start[0]}, {start[1]})")
    assert rows["goal"].startswith(f"({goal[0]}, {goal[1]})")
    assert rows["length"].startswith(f"{expected.length:.4f} cells ({expected.length_m:.4f} m")
    assert rows["expanded"] == f"{expected.nodes_expanded} nodes"
    assert rows["generated"] == f"{expected.nodes_generated} nodes"
    assert rows["jump points"].startswith(str(expected.jump_points))
    assert rows["turning pts"] == str(expected.turning_points)
    assert rows["search time"].endswith(" ms")
    assert rows["optimal"].startswith("guaranteed")
    assert rows["algorithm"].startswith("jps")


def test_json_has_the_plan_result_fields(capsys):
    code, out, err = run(capsys, "plan", "complex30", "--json")
    assert code == 0, err
    doc = json.loads(out)
    start, goal = maps.default_query("complex30")
    expected = ibjps.plan(maps.bundled("complex30"), start, goal, "ibjps").to_dict()
    assert set(expected) <= set(doc)
    for key in ("found", "waypoints", "raw_waypoints", "length", "length_m", "nodes_expanded", "nodes_generated",
                "jump_points", "turning_points", "algorithm", "options", "guaranteed_optimal", "start", "goal",
                "open_cells"):
        assert doc[key] == expected[key], key
    assert doc["algorithm"] == "IHFNO-BJPS" and doc["guaranteed_optimal"] is False
    assert doc["map"] == "bundled:complex30"
    assert doc["search_time_s"] < 1.0  # compile/load time is not in it


def test_explicit_start_and_goal(capsys):
    code, out, err = run(capsys, "plan", "complex30", "--start", "1,28", "--goal=10,1", "-a", "astar", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["start"] == [1, 28] and doc["goal"] == [10, 1]
    assert doc["length"] == pytest.approx(ibjps.plan(maps.bundled("complex30"), (1, 28), (10, 1), "astar").length)


def test_one_default_end_when_only_the_other_is_given(capsys):
    code, out, _ = run(capsys, "plan", "complex30", "--goal", "10,1", "--json")
    assert code == 0
    doc = json.loads(out)
    assert doc["start"] == list(maps.default_query("complex30")[0]) and doc["goal"] == [10, 1]


@pytest.mark.parametrize("argv, check", [
    (["-a", "jps", "--heuristic", "manhattan"], lambda d: d["options"]["heuristic"] == "manhattan"
     and d["guaranteed_optimal"] is False),
    (["--no-prune"], lambda d: d["options"]["prune"] is False and d["waypoints"] == d["raw_waypoints"]),
    (["-a", "bjps", "--prune"], lambda d: d["options"]["prune"] is True),
    (["-a", "jps", "--corner-cutting"], lambda d: d["options"]["corner_cutting"] is True),
    (["-a", "bjps", "--meet", "first"], lambda d: d["options"]["meet"] == "first" and not d["guaranteed_optimal"]),
    (["-a", "astar", "--weight", "1.5"], lambda d: d["options"]["weight"] == 1.5 and not d["guaranteed_optimal"]),
    (["-a", "jps", "--weight", "dynamic"], lambda d: d["options"]["weight"] == "dynamic"),
])
def test_options_reach_the_planner(capsys, argv, check):
    code, out, err = run(capsys, "plan", "complex30", "--json", *argv)
    assert code == 0, err
    assert check(json.loads(out))


# ----------------------------------------------------------------------------- --plot
def test_plot_writes_a_png(capsys, tmp_path):
    png = tmp_path / "plan.png"
    code, out, err = run(capsys, "plan", "complex50", "--plot", png)
    assert code == 0, err
    assert png.read_bytes()[:8] == PNG_MAGIC and png.stat().st_size > 5000
    assert str(png) in out


def test_plot_with_json_keeps_stdout_json(capsys, tmp_path):
    png = tmp_path / "plan.png"
    code, out, _ = run(capsys, "plan", "complex30", "--json", "--plot", png)
    assert code == 0
    assert json.loads(out)["plot"] == str(png)
    assert png.stat().st_size > 5000


# ----------------------------------------------------------------------------- results and errors
def test_unreachable_goal_exits_1_and_reports_it(capsys, walled_map, tmp_path):
    code, out, err = run(capsys, "plan", walled_map, "--start", "0,0", "--goal", "7,3")
    assert code == 1
    assert err == ""
    assert table(out)["found"].startswith("no")
    code, out, err = run(capsys, "plan", walled_map, "--start", "0,0", "--goal", "7,3", "--json",
                         "--plot", tmp_path / "none.png")
    assert code == 1 and err == ""
    doc = json.loads(out)  # strict JSON: no Infinity
    assert doc["found"] is False and doc["length"] is None and doc["waypoints"] == []
    assert (tmp_path / "none.png").stat().st_size > 1000


@pytest.mark.parametrize("argv, fragments", [
    (["--start", "4,1"], ["start", "(4, 1)", "obstacle"]),  # complex30: (4, 1) is blocked
    (["--goal", "30,3"], ["goal", "(30, 3)", "off the map"]),
    (["--start", "-1,3"], ["start", "(-1, 3)", "off the map"]),
    (["--start", "3"], ["--start", "X,Y"]),
    (["--start", "a,b"], ["--start", "'a,b'"]),
    (["--start", "1,2,3"], ["--start"]),
    (["--start", "1.5,2"], ["--start", "integers", "--world"]),
    (["--start", "nan,2"], ["--start", "finite"]),
    (["-a", "nope"], ["nope", "jps", "ibjps"]),
    (["--heuristic", "nope"], ["nope", "octile"]),
    (["--weight", "nope"], ["nope", "dynamic"]),
    (["--meet", "nope"], ["--meet", "optimal", "first"]),
])
def test_user_errors_exit_2_with_one_line(capsys, argv, fragments):
    assert maps.bundled("complex30").blocked[1, 4]
    code, out, err = run(capsys, "plan", "complex30", *argv)
    assert out == ""
    assert_user_error(code, err, *fragments)


def test_map_file_needs_start_and_goal(capsys, walled_map):
    code, _, err = run(capsys, "plan", walled_map, "--start", "0,0")
    assert_user_error(code, err, "--goal", "bundled")


def test_missing_map(capsys, tmp_path):
    code, _, err = run(capsys, "plan", tmp_path / "nope.map", "--start", "0,0", "--goal", "1,1")
    assert_user_error(code, err, "nope.map")


# ----------------------------------------------------------------------------- --world
def test_world_coordinates_on_a_ros_map(capsys, ros_map):
    grid = ibjps.load_map(ros_map)
    assert grid.resolution == 0.5 and tuple(grid.origin[:2]) == (-3.0, 2.0)
    # cell (1, 28) has its centre at x = -3 + 1.5 * 0.5, y = 2 + (30 - 28 - 0.5) * 0.5
    assert grid.cell_to_world(1, 28) == pytest.approx((-2.25, 2.75))
    code, out, err = run(capsys, "plan", ros_map, "--world", "--start", "-2.25,2.75", "--goal", "11.3,16.2",
                         "-a", "jps", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["start"] == [1, 28]
    assert doc["goal"] == list(grid.world_to_cell(11.3, 16.2)) == [28, 1]
    assert doc["length_m"] == pytest.approx(0.5 * doc["length"])
    # any point inside a cell's square selects that cell
    code, out, _ = run(capsys, "plan", ros_map, "--world", "--start=-2.49,2.51", "--goal", "11.01,16.49",
                       "-a", "jps", "--json")
    assert code == 0
    assert json.loads(out)["start"] == [1, 28] and json.loads(out)["goal"] == [28, 1]
    # the text output names both frames
    code, out, _ = run(capsys, "plan", ros_map, "--world", "--start", "-2.25,2.75", "--goal", "11.25,16.25")
    assert code == 0
    rows = table(out)
    assert rows["start"] == "(1, 28)  [-2.25, 2.75 m]"
    assert "0.5 m/cell" in rows["length"]


def test_world_point_off_the_map(capsys, ros_map):
    code, _, err = run(capsys, "plan", ros_map, "--world", "--start", "-3.5,2.75", "--goal", "11.25,16.25")
    assert_user_error(code, err, "start", "-3.5", "m", "off the map")


def test_without_world_the_same_numbers_are_cells(capsys, ros_map):
    code, _, err = run(capsys, "plan", ros_map, "--start", "-2,2", "--goal", "11,16")
    assert_user_error(code, err, "start", "(-2, 2)", "off the map")


# ----------------------------------------------------------------------------- as a process
def test_exit_codes_as_a_process(walled_map):
    cmd = [sys.executable, "-m", "ibjps", "plan", str(walled_map), "--start", "0,0", "-a", "jps"]
    ok = subprocess.run([*cmd, "--goal", "2,3", "--json"], capture_output=True, text=True, timeout=300)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["length"] == pytest.approx(1 + 2 * math.sqrt(2))
    none = subprocess.run([*cmd, "--goal", "7,3"], capture_output=True, text=True, timeout=300)
    assert none.returncode == 1 and none.stderr == ""
    bad = subprocess.run([*cmd, "--goal", "3,3"], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr
    assert np.any(ibjps.load_map(walled_map).blocked[3, 3])
