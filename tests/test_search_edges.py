"""Edge cases of the planners: trivial and degenerate queries, the corner rule, errors, Planner reuse and pool
growth, and the PlanResult contract (frozen, read-only arrays, JSON, dense cells)."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import ibjps
from ibjps.grid import GridMap
from oracle import optimal_lengths
from pathcheck import check_grid_path

SQRT2 = math.sqrt(2.0)
ALL = ("dijkstra", "astar", "jps", "bjps", "JPS", "BJPS", "IHF-BJPS", "ibjps", "I-A*")
OPTIMAL = ("dijkstra", "astar", "jps", "bjps", "JPS", "BJPS")
BIDIRECTIONAL = ("bjps", "BJPS", "IHF-BJPS", "ibjps")


def grid_of(rows: list[str]) -> GridMap:
    """A map from strings: ``#`` blocked, anything else free; row 0 first."""
    return GridMap(np.array([[c == "#" for c in r] for r in rows], dtype=bool))


def octile(a, b) -> float:
    dx, dy = abs(a[0] - b[0]), abs(a[1] - b[1])
    return max(dx, dy) + (SQRT2 - 1) * min(dx, dy)


# ----------------------------------------------------------------------------- trivial queries
@pytest.mark.parametrize("alg", ALL)
def test_start_equals_goal(alg):
    grid = grid_of(["....", ".#..", "...."])
    res = ibjps.plan(grid, (2, 1), (2, 1), alg)
    assert res.found
    assert res.length == 0.0 and res.length_m == 0.0
    assert res.waypoints.tolist() == [[2, 1]]
    assert res.cells().tolist() == [[2, 1]]
    assert res.turning_points == 0


@pytest.mark.parametrize("alg", ALL)
@pytest.mark.parametrize("goal, expected", [((3, 2), 1.0), ((1, 2), 1.0), ((2, 1), 1.0), ((2, 3), 1.0),
                                            ((3, 3), SQRT2), ((1, 1), SQRT2), ((3, 1), SQRT2), ((1, 3), SQRT2)])
def test_adjacent_start_and_goal(alg, goal, expected):
    grid = grid_of(["#####", "#...#", "#...#", "#...#", "#####"])
    res = ibjps.plan(grid, (2, 2), goal, alg)
    assert res.found
    assert res.length == pytest.approx(expected, abs=1e-12)
    assert res.waypoints.tolist() == [[2, 2], list(goal)]


@pytest.mark.parametrize("alg", ALL)
def test_diagonal_past_a_blocked_corner(alg):
    # (0, 0) -> (1, 1) with (1, 0) blocked: the diagonal cuts the corner of (1, 0)
    grid = grid_of([".#.", "...", "..."])
    strict = ibjps.plan(grid, (0, 0), (1, 1), alg)
    assert strict.found
    assert strict.length == pytest.approx(2.0)  # around through (0, 1); never the diagonal
    assert check_grid_path(grid.blocked, strict.raw_waypoints, (0, 0), (1, 1)) == pytest.approx(2.0)
    assert [0, 0] in strict.cells().tolist() and [0, 1] in strict.cells().tolist()
    cut = ibjps.plan(grid, (0, 0), (1, 1), alg, corner_cutting=True)
    assert cut.found
    check_grid_path(grid.blocked, cut.raw_waypoints, (0, 0), (1, 1), corner_cutting=True)
    if alg in OPTIMAL:
        assert cut.length == pytest.approx(SQRT2)
        assert cut.waypoints.tolist() == [[0, 0], [1, 1]]
    else:
        assert SQRT2 - 1e-12 <= cut.length <= 2.0 + 1e-12


@pytest.mark.parametrize("alg", ALL)
@pytest.mark.parametrize("corner_cutting", [False, True])
def test_diagonal_between_two_blocked_cells_is_never_taken(alg, corner_cutting):
    grid = grid_of([".#", "#."])
    res = ibjps.plan(grid, (0, 0), (1, 1), alg, corner_cutting=corner_cutting)
    assert not res.found


# ----------------------------------------------------------------------------- unreachable goals
@pytest.mark.parametrize("alg", ALL)
@pytest.mark.parametrize("meet", ["optimal", "first"])
def test_unreachable_goal(alg, meet):
    grid = grid_of(["...#....", "...#....", "...#....", "...#...."])
    res = ibjps.plan(grid, (0, 0), (7, 3), alg, meet=meet)
    assert res.found is False
    assert math.isinf(res.length) and math.isinf(res.length_m)
    assert res.waypoints.shape == (0, 2) and res.raw_waypoints.shape == (0, 2)
    assert res.cells().shape == (0, 2)
    assert res.turning_points == 0
    assert res.nodes_expanded > 0  # it did search
    assert res.to_dict()["found"] is False


@pytest.mark.parametrize("alg", ALL)
def test_goal_walled_in(alg):
    # the goal's component is a single cell surrounded by obstacles; the start's side is big
    rows = ["." * 9 for _ in range(9)]
    rows[3], rows[4], rows[5] = "...###...", "...#.#...", "...###..."
    res = ibjps.plan(grid_of(rows), (0, 0), (4, 4), alg)
    assert not res.found and math.isinf(res.length)


# ----------------------------------------------------------------------------- degenerate maps
@pytest.mark.parametrize("alg", ALL)
@pytest.mark.parametrize("n", [2, 3, 17])
def test_one_row_and_one_column_corridors(alg, n):
    row = GridMap(np.zeros((1, n), dtype=bool))
    res = ibjps.plan(row, (0, 0), (n - 1, 0), alg)
    assert res.found and res.length == pytest.approx(n - 1)
    assert res.turning_points == 0
    assert res.cells().tolist() == [[x, 0] for x in range(n)]
    col = GridMap(np.zeros((n, 1), dtype=bool))
    res = ibjps.plan(col, (0, n - 1), (0, 0), alg)
    assert res.found and res.length == pytest.approx(n - 1)
    assert res.cells().tolist() == [[0, y] for y in range(n - 1, -1, -1)]
    if n > 2:  # a blocked cell in the middle cuts the corridor
        blocked = np.zeros((1, n), dtype=bool)
        blocked[0, n // 2] = True
        assert not ibjps.plan(GridMap(blocked), (0, 0), (n - 1, 0), alg).found


def test_no_obstacles_gives_octile_or_euclidean_lengths():
    grid = GridMap(np.zeros((30, 41), dtype=bool))
    planner = ibjps.Planner(grid)
    rng = np.random.default_rng(3)
    for _ in range(40):
        a = (int(rng.integers(41)), int(rng.integers(30)))
        b = (int(rng.integers(41)), int(rng.integers(30)))
        for alg in OPTIMAL:
            res = planner.plan(a, b, alg)
            assert res.length == pytest.approx(octile(a, b), abs=1e-9), (alg, a, b)
        # the weighted searches may wander, but pruning sees the goal from the start: one straight segment
        res = planner.plan(a, b, "ibjps")
        assert res.length == pytest.approx(math.dist(a, b), abs=1e-9), (a, b)
        assert len(res.waypoints) == (1 if a == b else 2)


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("what", ["start", "goal"])
@pytest.mark.parametrize("cell, fragment", [((5, 1), "(5, 1)"), ((-1, 0), "(-1, 0)"), ((0, 3), "(0, 3)"),
                                            ((1, 1), "(1, 1)")])
def test_bad_start_or_goal_is_a_cell_error(what, cell, fragment):
    grid = grid_of(["....", ".#..", "...."])  # (1, 1) is blocked; the others are off the map
    query = {"start": (0, 0), "goal": (3, 2)}
    query[what] = cell
    for call in (lambda: ibjps.plan(grid, query["start"], query["goal"], "jps"),
                 lambda: ibjps.Planner(grid).plan(query["start"], query["goal"], "ibjps")):
        with pytest.raises(ibjps.CellError) as info:
            call()
        assert isinstance(info.value, ValueError)
        assert what in str(info.value) and fragment in str(info.value)


@pytest.mark.parametrize("cell", [(0.5, 1), "ab", (1, 2, 3), None])
def test_malformed_cell_is_a_cell_error(cell):
    grid = grid_of(["....", "....", "...."])
    with pytest.raises(ibjps.CellError, match="start"):
        ibjps.plan(grid, cell, (1, 1))


@pytest.mark.parametrize("options, valid", [
    ({"algorithm": "jsp"}, ["jps", "bjps", "ibjps", "astar", "IHF-BJPS"]),
    ({"heuristic": "cosine"}, ["octile", "euclidean", "manhattan", "chebyshev"]),
    ({"weight": "heavy"}, ["dynamic"]),
    ({"meet": "middle"}, ["optimal", "first"]),
])
def test_bad_names_list_the_valid_ones(options, valid):
    grid = grid_of(["....", "...."])
    options = {"algorithm": "jps", **options}
    with pytest.raises(ValueError) as info:
        ibjps.plan(grid, (0, 0), (3, 1), **options)
    message = str(info.value)
    bad = next(v for v in options.values() if v != "jps")
    assert repr(bad) in message or bad in message
    for name in valid:
        assert name in message


@pytest.mark.parametrize("weight", [-1, float("nan"), float("inf")])
def test_bad_weight_values(weight):
    with pytest.raises(ValueError, match="weight"):
        ibjps.plan(grid_of(["...."]), (0, 0), (3, 0), "jps", weight=weight)


def test_optimality_flag_follows_the_configuration():
    grid = grid_of(["....", "...."])
    assert ibjps.plan(grid, (0, 0), (3, 1), "astar").guaranteed_optimal
    assert not ibjps.plan(grid, (0, 0), (3, 1), "astar", heuristic="manhattan").guaranteed_optimal
    assert not ibjps.plan(grid, (0, 0), (3, 1), "jps", heuristic="manhattan").guaranteed_optimal
    assert not ibjps.plan(grid, (0, 0), (3, 1), "jps", weight=2).guaranteed_optimal
    assert not ibjps.plan(grid, (0, 0), (3, 1), "bjps", meet="first").guaranteed_optimal
    assert ibjps.plan(grid, (0, 0), (3, 1), "bjps", heuristic="chebyshev").guaranteed_optimal
    assert not ibjps.plan(grid, (0, 0), (3, 1), "ibjps").guaranteed_optimal


# ----------------------------------------------------------------------------- Planner reuse
def _fields(res):
    return (res.found, res.length, res.waypoints.tolist(), res.raw_waypoints.tolist(), res.nodes_expanded,
            res.nodes_generated, res.jump_points, res.turning_points, res.open_cells.tolist(), res.algorithm,
            dict(res.options), res.start, res.goal)


def test_reused_planner_matches_fresh_planners():
    """200 mixed queries (every algorithm, both meeting rules, both corner rules, unreachable goals, start =
    goal) through one Planner give exactly what a fresh Planner gives: the O(1) reset leaks nothing."""
    rng = np.random.default_rng(11)
    blocked = rng.random((40, 50)) < 0.3
    blocked[:, 30] = True  # a wall: x > 30 is unreachable from x < 30
    blocked[5:10, 5:10] = True
    blocked[7, 7] = False  # a free cell walled in
    grid = GridMap(blocked)
    free = np.argwhere(~blocked)[:, ::-1]
    left = free[free[:, 0] < 30]
    planner = ibjps.Planner(grid)
    kinds = {"found": 0, "unreachable": 0}
    for k in range(200):
        alg = ALL[k % len(ALL)]
        pool = left if k % 3 else free  # two thirds on one side, a third anywhere (often unreachable)
        a = tuple(int(v) for v in pool[rng.integers(len(pool))])
        b = (7, 7) if k % 17 == 0 else tuple(int(v) for v in pool[rng.integers(len(pool))])
        if k % 23 == 0:
            b = a
        opts = {"meet": "first" if k % 5 == 0 else None, "corner_cutting": True if k % 7 == 0 else None}
        reused = planner.plan(a, b, alg, **opts)
        fresh = ibjps.plan(grid, a, b, alg, **opts)
        assert _fields(reused) == _fields(fresh), (k, alg, a, b, opts)
        kinds["found" if reused.found else "unreachable"] += 1
    assert kinds["found"] > 50 and kinds["unreachable"] > 30


def test_planner_pool_growth_keeps_results_optimal():
    rng = np.random.default_rng(5)
    blocked = rng.random((200, 200)) < 0.25
    labels, _ = GridMap(blocked).connected_components()
    main = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    cells = np.argwhere(labels == main)[:, ::-1]  # (x, y) of the largest component, row by row
    # far-apart pairs in that component: corner to corner, side to side
    picks = [cells[0], cells[-1], cells[np.argmin(cells[:, 0])], cells[np.argmax(cells[:, 0])]]
    queries = [(tuple(map(int, picks[0])), tuple(map(int, picks[1]))),
               (tuple(map(int, picks[2])), tuple(map(int, picks[3]))),
               (tuple(map(int, picks[1])), tuple(map(int, picks[2])))]
    grid = GridMap(blocked)
    small = ibjps.Planner(grid, initial_capacity=16)
    before = small.search_state_bytes()["node_pools"]
    for a, b in queries:
        expected = optimal_lengths(blocked, a)[b[1], b[0]]
        assert np.isfinite(expected)
        for alg in ("dijkstra", "astar", "jps", "bjps"):
            res = small.plan(a, b, alg)
            assert res.found and res.length == pytest.approx(expected, abs=1e-9), (alg, a, b)
            check_grid_path(blocked, res.waypoints, a, b)
            assert _fields(res) == _fields(ibjps.plan(grid, a, b, alg))
    assert small.search_state_bytes()["node_pools"] > before  # the pools did grow


# ----------------------------------------------------------------------------- the PlanResult contract
@pytest.fixture(scope="module")
def result():
    grid = ibjps.maps.bundled("complex30")
    start, goal = ibjps.maps.default_query("complex30")
    return ibjps.plan(grid, start, goal, "ibjps")


def test_result_is_frozen(result):
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.length = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.waypoints = np.zeros((2, 2), dtype=np.int64)
    with pytest.raises(TypeError):
        result.options["prune"] = False


@pytest.mark.parametrize("name", ["waypoints", "raw_waypoints", "open_cells"])
def test_result_arrays_are_read_only(result, name):
    array = getattr(result, name)
    assert not array.flags.writeable
    before = array.copy()
    with pytest.raises(ValueError):
        array[0, 0] = 99
    assert np.array_equal(getattr(result, name), before)


def test_to_dict_is_json(result):
    doc = json.loads(json.dumps(result.to_dict(), allow_nan=False))
    assert doc["found"] is True
    assert doc["waypoints"] == result.waypoints.tolist()
    assert doc["raw_waypoints"] == result.raw_waypoints.tolist()
    assert doc["length"] == result.length and doc["algorithm"] == "IHFNO-BJPS"
    assert doc["start"] == list(result.start) and doc["goal"] == list(result.goal)
    assert doc["options"]["prune"] is True
    slim = result.to_dict(arrays=False)
    assert "waypoints" not in slim and "open_cells" not in slim
    json.dumps(slim, allow_nan=False)
    unreachable = ibjps.plan(grid_of([".#."]), (0, 0), (2, 0), "jps").to_dict()
    assert json.loads(json.dumps(unreachable))["found"] is False


@pytest.mark.parametrize("alg", ALL)
def test_cells_is_a_dense_8_connected_path(alg):
    rng = np.random.default_rng(2)
    blocked = rng.random((35, 45)) < 0.3
    blocked[1, 1] = blocked[33, 43] = False
    grid = GridMap(blocked)
    expected = optimal_lengths(blocked, (1, 1))[33, 43]
    assert np.isfinite(expected)
    res = ibjps.plan(grid, (1, 1), (43, 33), alg)
    cells = res.cells()
    assert cells.dtype.kind == "i" and cells.shape[1] == 2
    assert tuple(cells[0]) == (1, 1) and tuple(cells[-1]) == (43, 33)
    steps = np.abs(np.diff(cells, axis=0))
    assert np.all(steps.max(axis=1) == 1)  # unit steps: no jumps, no repeats
    assert not blocked[cells[:, 1], cells[:, 0]].any()
    for wp in res.waypoints.tolist():  # it passes through every waypoint
        assert wp in cells.tolist()
    if not res.options["prune"]:  # an 8-direction path: its cells are its steps
        costs = np.where(steps.sum(axis=1) == 2, SQRT2, 1.0)
        assert costs.sum() == pytest.approx(res.length, abs=1e-9)
        assert check_grid_path(blocked, cells, (1, 1), (43, 33)) == pytest.approx(res.length, abs=1e-9)


def test_planner_adds_a_direction_for_bidirectional_queries():
    """A Planner starts with one direction's pools; a bidirectional query must get the second one, and
    growing must keep the per-query stamp (stale per-cell records must never look current)."""
    rng = np.random.default_rng(5)
    blocked = rng.random((60, 60)) < 0.3
    blocked[0, 0] = blocked[59, 59] = False
    grid = ibjps.GridMap(blocked)
    reused = ibjps.Planner(grid, initial_capacity=16)
    from ibjps.search.state import pool_shape

    assert pool_shape(reused._S)[0] == 1
    n_pad = 62 * 62
    # one-directional searches keep (stamp, forward ref) per cell: 8 bytes, not 12
    reused.plan((0, 0), (59, 59), "jps")
    assert reused.search_state_bytes()["per_cell_state"] == 8 * n_pad
    free = np.argwhere(~blocked)
    for k in range(60):
        (sy, sx), (gy, gx) = free[rng.integers(0, len(free), 2)]
        alg = ("jps", "bjps", "astar", "ibjps")[k % 4]
        a = reused.plan((int(sx), int(sy)), (int(gx), int(gy)), alg)
        b = ibjps.Planner(grid).plan((int(sx), int(sy)), (int(gx), int(gy)), alg)
        assert a.found == b.found and a.length == pytest.approx(b.length) and a.nodes_expanded == b.nodes_expanded
    assert pool_shape(reused._S)[0] == 2
    assert reused.search_state_bytes()["per_cell_state"] == 12 * n_pad


def test_bidirectional_kernel_refuses_one_directional_state():
    """Run directly on state made for one direction, the bidirectional search must refuse, not write past
    the per-cell records."""
    from ibjps.search import engine
    from ibjps.search.state import STATUS_STATE_TOO_NARROW, new_state

    grid = ibjps.GridMap(np.zeros((5, 5), dtype=bool))
    planner = ibjps.Planner(grid)
    model = planner._model(False)
    S = new_state(7 * 7, 64, directions=1)
    hk, wmode, wconst = ibjps.search.presets.resolve("bjps").kernel_args()
    status = engine.search(S, model, 7, 8, 40, engine.POLICY_JUMPS, True, False, False, hk, wmode, wconst)
    assert status == STATUS_STATE_TOO_NARROW
    assert S[0].shape == (49, 2) and not S[0].any()  # nothing written
