"""Scenario families: each draws solvable, reproducible scenarios that start collision-free, with what its
module doc promises (agent counts, kinds and sizes, corridor widths, doorway stops, boxes of cells)."""

import math

import numpy as np
import pytest

from ibjps import maps
from ibjps.local import FourWheelDiffDrive
from ibjps.sim.scenarios import AGENT_KEEP_AWAY_M, FAMILIES, OWN_MAP, random_scenario, scenario, scenario_family
from ibjps.sim.world import REACTIVE, WAYPOINTS, Agent, MovingObstacle

ROBOT = FourWheelDiffDrive()
SMALL = {"shuttles", "wanderers", "static"}  # on a bundled map: the small one keeps the test fast


def _draw(family, seed):
    return scenario_family(family, seed, maps.bundled("complex30") if family in SMALL else None)


def _same(a, b):
    return (a.name == b.name and a.start_pose == b.start_pose and a.goal_xy == b.goal_xy and a.moving == b.moving
            and np.array_equal(a.unknown_cells, b.unknown_cells) and np.array_equal(a.grid.blocked, b.grid.blocked)
            and a.max_time_s == b.max_time_s)


@pytest.mark.parametrize("family", FAMILIES)
def test_a_family_scenario_is_reproducible_solvable_and_collision_free_at_the_start(family):
    sc = _draw(family, 11)
    assert _same(sc, _draw(family, 11)) and sc.family == family and sc.name == f"{family}-11"
    assert not _same(sc, _draw(family, 12))
    # solvable: the omniscient robot arrives in time (and the limit is finite)
    assert sc.oracle_time_s is not None and 0 < sc.oracle_time_s <= sc.max_time_s < math.inf
    world = sc.world()
    gap, _ = world.clearance(sc.start_pose, ROBOT.collision_circles(), 0.0)
    assert gap > 0
    gx, gy = sc.grid.world_to_cell(*sc.goal_xy)
    assert not world.truth.blocked[gy, gx]
    p = world.positions(0.0)
    for k, ob in enumerate(sc.moving):
        assert world.truth.clearance(p[k:k + 1], cap_m=2.0)[0] >= (ob.size_m if isinstance(ob, Agent) else 0)
        if isinstance(ob, Agent):
            assert min(math.dist(p[k], sc.start_pose[:2]), math.dist(p[k], sc.goal_xy)) >= AGENT_KEEP_AWAY_M
            for j in range(k):
                assert math.dist(p[k], p[j]) > ob.size_m + sc.moving[j].size_m


def test_shuttles_are_random_scenario_and_random_seed_is_their_other_name():
    for seed in (3, 4):
        sc = scenario_family("shuttles", seed)
        if sc.redraws == 0:
            old = random_scenario(seed)
            assert old.moving == sc.moving and np.array_equal(old.unknown_cells, sc.unknown_cells)
            assert old.start_pose == sc.start_pose and old.grid.name == sc.grid.name
    assert _same(scenario("random-4"), scenario("shuttles-4"))
    with pytest.raises(ValueError, match="unknown scenario"):
        scenario("nope-3")
    with pytest.raises(ValueError, match="own map"):
        scenario_family("crowd", 1, maps.bundled("complex30"))


@pytest.mark.parametrize("seed", [1, 2])
def test_what_each_family_contains(seed):
    kinds = {f: _draw(f, seed) for f in FAMILIES}
    assert all(isinstance(o, MovingObstacle) for o in kinds["shuttles"].moving)
    w = kinds["wanderers"]
    assert 2 <= len(w.moving) <= 5 and len(w.unknown_cells) <= 3
    for a in w.moving:
        assert a.behaviour == WAYPOINTS and 0.2 <= a.radius_m <= 0.35
        assert min(a.speeds_mps) >= 0.3 and max(a.speeds_mps) <= 1.2 and max(a.pauses_s) <= 3.0
    c = kinds["crowd"]
    assert 4 <= len(c.moving) <= 8 and all(a.behaviour == REACTIVE for a in c.moving)
    assert c.grid.resolution <= 0.1
    assert kinds["static"].moving == () and len(kinds["static"].unknown_cells) >= 2
    d = kinds["doorway"]
    assert d.moving and d.grid.resolution <= 0.1
    for a in d.moving:
        assert a.route[2][0] == pytest.approx(d.grid.width * d.grid.resolution / 2, abs=0.1)  # in the wall
        assert 2.0 <= a.pauses_s[1] <= 5.0 and 2.0 <= a.pauses_s[5] <= 5.0  # the stops there
    cor = kinds["corridor"]
    assert cor.grid.resolution <= 0.1 and cor.moving
    # the corridor's width at the start, measured across it on the map
    col = cor.grid.world_to_cell(*cor.start_pose[:2])[0]
    width = np.sum(~cor.grid.blocked[:, col]) * cor.grid.resolution
    assert 1.5 - 0.1 <= width <= 2.5 + 0.1
    # head-on and overtaken: some go the robot's way more slowly
    ahead = [a for a in cor.moving if a.route[1][0] > a.route[0][0]]
    towards = [a for a in cor.moving if a.route[1][0] < a.route[0][0]]
    assert towards or ahead
    assert all(max(a.speeds_mps) <= 0.6 for a in ahead)


def test_static_family_puts_boxes_of_several_cells():
    boxes = 0
    for seed in range(1, 5):
        cells = {tuple(c) for c in _draw("static", seed).unknown_cells}
        # a cell with a blocked unknown neighbour belongs to a box
        boxes += any((x + 1, y) in cells or (x, y + 1) in cells for x, y in cells)
    assert boxes >= 2


def test_own_map_families_use_fine_maps():
    for f in OWN_MAP:
        assert 0.05 <= _draw(f, 5).grid.resolution <= 0.1
