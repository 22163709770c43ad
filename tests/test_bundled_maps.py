"""The bundled complex-environment maps (ibjps.maps) and their generator."""

from __future__ import annotations

import importlib.util
from collections import deque
from importlib import resources

import numpy as np
import pytest

from ibjps import GridMap, maps

SIZES = {"complex30": 30, "complex50": 50, "complex80": 80}
#: the straight start-goal segment must pass through at least this many separate obstacles
MIN_CROSSINGS = {"complex30": 6, "complex50": 9, "complex80": 15}


def _make_bundled():
    """The generator script, imported from its file (it does not need ibjps)."""
    path = resources.files("ibjps.grid.data").joinpath("make_bundled.py")
    spec = importlib.util.spec_from_file_location("_ibjps_make_bundled", str(path))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _crossings(grid: GridMap, start, goal, step: float = 0.01) -> int:
    """Separate obstacle runs met along the straight segment between the cell centres."""
    (x0, y0), (x1, y1) = start, goal
    t = np.linspace(0.0, 1.0, int(np.hypot(x1 - x0, y1 - y0) / step) + 2)
    xs = np.floor(x0 + t * (x1 - x0) + 0.5).astype(int)
    ys = np.floor(y0 + t * (y1 - y0) + 0.5).astype(int)
    hit = grid.blocked[ys, xs].astype(np.int8)
    return int(np.count_nonzero(np.diff(hit) == 1) + hit[0])


def _bfs(grid: GridMap, start, goal) -> int | None:
    dist = {tuple(start): 0}
    queue = deque([tuple(start)])
    while queue:
        x, y = queue.popleft()
        if (x, y) == tuple(goal):
            return dist[(x, y)]
        for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if n not in dist and grid.is_free(*n):
                dist[n] = dist[(x, y)] + 1
                queue.append(n)
    return None


def test_names():
    assert maps.names() == ["complex30", "complex50", "complex80"]


@pytest.mark.parametrize("name", sorted(SIZES))
def test_size_name_resolution(name):
    grid = maps.bundled(name)
    assert isinstance(grid, GridMap)
    assert grid.shape == (SIZES[name], SIZES[name])
    assert grid.name == name
    assert grid.resolution == 1.0
    assert grid.origin == (0.0, 0.0, 0.0)
    assert maps.bundled(name) is grid  # cached, immutable


@pytest.mark.parametrize("name", sorted(SIZES))
def test_dense_obstacles(name):
    blocked = 1.0 - maps.bundled(name).free_share
    assert 0.25 <= blocked <= 0.32


@pytest.mark.parametrize("name", sorted(SIZES))
def test_query_free_connected_and_corner_placed(name):
    grid = maps.bundled(name)
    start, goal = maps.default_query(name)
    n = SIZES[name]
    grid.check_cell(start, "start")
    grid.check_cell(goal, "goal")
    labels, count = grid.connected_components()
    assert labels[start[1], start[0]] == labels[goal[1], goal[0]] != 0
    assert count == 1  # every free cell is reachable
    # start bottom-left (small x, large row index), goal top-right, as in the paper's figures
    assert start[0] < n / 10 and start[1] > 0.9 * n
    assert goal[0] > 0.9 * n and goal[1] < n / 10


@pytest.mark.parametrize("name", sorted(SIZES))
def test_search_has_to_work(name):
    grid = maps.bundled(name)
    start, goal = maps.default_query(name)
    assert _crossings(grid, start, goal) >= MIN_CROSSINGS[name]
    steps = _bfs(grid, start, goal)
    manhattan = abs(goal[0] - start[0]) + abs(goal[1] - start[1])
    assert steps is not None
    assert steps > manhattan  # no monotone staircase gets through


def test_describe():
    d = maps.describe("complex50")
    assert d["name"] == "complex50"
    assert (d["width"], d["height"]) == (50, 50)
    assert d["start"] == maps.default_query("complex50")[0]
    assert d["goal"] == maps.default_query("complex50")[1]
    assert d["resolution"] == 1.0
    assert "complex" in d["description"]


@pytest.mark.parametrize("call", [maps.bundled, maps.default_query, maps.describe])
def test_unknown_name_lists_valid_names(call):
    with pytest.raises(ValueError, match="complex30, complex50, complex80"):
        call("complex31")
    with pytest.raises(ValueError):
        call(["not", "hashable"])


def test_shipped_files_are_movingai():
    data = resources.files("ibjps.grid.data")
    for name, n in SIZES.items():
        lines = data.joinpath(f"{name}.map").read_text(encoding="utf-8").splitlines()
        assert lines[:4] == ["type octile", f"height {n}", f"width {n}", "map"]
        rows = lines[4:]
        assert len(rows) == n and all(len(r) == n and set(r) <= {".", "@"} for r in rows)
        assert np.array_equal(np.array([[c == "@" for c in r] for r in rows]), maps.bundled(name).blocked)


def test_regeneration_is_deterministic():
    gen = _make_bundled()
    data = resources.files("ibjps.grid.data")
    files = gen.build_all()
    assert set(files) == {"complex30.map", "complex50.map", "complex80.map", "bundled.json"}
    for fname, text in files.items():
        assert data.joinpath(fname).read_text(encoding="utf-8") == text, f"{fname} differs from make_bundled"


def test_generator_statistics_agree():
    gen = _make_bundled()
    grid = maps.bundled("complex30")
    start, goal = maps.default_query("complex30")
    assert gen.bfs_steps(grid.blocked, start, goal) == _bfs(grid, start, goal)
    assert gen.crossings(grid.blocked, start, goal) == _crossings(grid, start, goal)


def test_load_map_reads_the_bundled_files():
    """The public MovingAI loader agrees with the private reader (needs ibjps.load_map)."""
    import ibjps

    path = resources.files("ibjps.grid.data").joinpath("complex30.map")
    with resources.as_file(path) as p:
        grid = ibjps.load_map(p)
    assert np.array_equal(grid.blocked, maps.bundled("complex30").blocked)
