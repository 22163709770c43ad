"""Planners against the independent scipy Dijkstra oracle on random grids (both movement models)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ibjps.grid import GridMap
from ibjps.planner import Planner
from oracle import optimal_lengths
from pathcheck import check_grid_path, segment_touches_blocked

OPTIMAL = ("dijkstra", "astar", "jps", "bjps", "JPS", "BJPS")
WEIGHTED = ("IHF-BJPS", "ibjps", "I-A*")


@st.composite
def grid_queries(draw):
    h = draw(st.integers(1, 24))
    w = draw(st.integers(1, 24))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4, 0.55]))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    blocked = rng.random((h, w)) < density
    free = np.argwhere(~blocked)
    if len(free) == 0:
        blocked[0, 0] = False
        free = np.argwhere(~blocked)
    sy, sx = free[draw(st.integers(0, len(free) - 1))]
    gy, gx = free[draw(st.integers(0, len(free) - 1))]
    corner = draw(st.booleans())
    return blocked, (int(sx), int(sy)), (int(gx), int(gy)), corner


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grid_queries())
def test_optimal_planners_match_dijkstra(q):
    blocked, start, goal, corner = q
    expected = optimal_lengths(blocked, start, corner)[goal[1], goal[0]]
    planner = Planner(GridMap(blocked))
    for alg in OPTIMAL:
        res = planner.plan(start, goal, alg, corner_cutting=corner)
        if np.isinf(expected):
            assert not res.found, alg
            continue
        assert res.found, alg
        assert res.guaranteed_optimal
        assert res.length == pytest.approx(expected, abs=1e-9), (alg, res.waypoints.tolist())
        assert check_grid_path(blocked, res.waypoints, start, goal, corner) == pytest.approx(res.length)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(grid_queries())
def test_weighted_and_pruned_paths_are_valid(q):
    blocked, start, goal, corner = q
    expected = optimal_lengths(blocked, start, corner)[goal[1], goal[0]]
    planner = Planner(GridMap(blocked))
    for alg in WEIGHTED:
        for meet in ("optimal", "first"):
            res = planner.plan(start, goal, alg, corner_cutting=corner, meet=meet)
            assert res.found == (not np.isinf(expected)), alg
            if not res.found:
                continue
            assert not res.guaranteed_optimal
            # the unpruned search path is a valid grid path, never shorter than the grid optimum
            raw = check_grid_path(blocked, res.raw_waypoints, start, goal, corner)
            assert raw >= expected - 1e-9
            # pruned segments see each other under the strict rule; pruning never lengthens
            assert res.length <= raw + 1e-9
            for a, b in zip(res.waypoints[:-1], res.waypoints[1:], strict=True):
                if not corner:
                    assert not segment_touches_blocked(blocked, a, b), (alg, a, b)


@pytest.mark.parametrize("seed", [11, 13, 14, 15])
def test_first_meeting_rule_is_valid_and_optimal_mode_is_optimal(seed):
    """The paper's "stop at the first overlap" gives a valid path, never shorter than the optimum, and does
    not claim optimality; the optimal stopping rule gives the optimum. The seeds are 60 x 60 maps (30 %
    blocked) on which the corner-to-corner query is reachable (asserted: an unreachable query would check
    nothing)."""
    rng = np.random.default_rng(seed)
    blocked = rng.random((60, 60)) < 0.3
    blocked[0, 0] = blocked[59, 59] = False
    planner = Planner(GridMap(blocked))
    exp = optimal_lengths(blocked, (0, 0))[59, 59]
    assert np.isfinite(exp), f"seed {seed}: the query is unreachable, pick another seed"
    first = planner.plan((0, 0), (59, 59), "bjps", meet="first")
    opt = planner.plan((0, 0), (59, 59), "bjps")
    assert opt.found and opt.guaranteed_optimal
    assert opt.length == pytest.approx(exp, abs=1e-9)
    assert first.found and not first.guaranteed_optimal
    assert check_grid_path(blocked, first.waypoints, (0, 0), (59, 59)) == pytest.approx(first.length)
    assert first.length >= exp - 1e-9


def test_first_meeting_rule_can_miss_the_optimum():
    """On these two maps the first meeting is strictly longer than the optimum: the two rules really
    differ (``meet="first"`` is not silently the optimal rule)."""
    longer = []
    for seed in (11, 15):
        rng = np.random.default_rng(seed)
        blocked = rng.random((60, 60)) < 0.3
        blocked[0, 0] = blocked[59, 59] = False
        first = Planner(GridMap(blocked)).plan((0, 0), (59, 59), "bjps", meet="first")
        longer.append(first.length - optimal_lengths(blocked, (0, 0))[59, 59])
    assert min(longer) > 1.0, longer
