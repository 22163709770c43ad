"""The omniscient reachability bound: exact on an empty room, later with an obstacle in the way, None when
an obstacle shuttles along the only corridor (no robot could pass it)."""

import math

import numpy as np
import pytest

import ibjps
from ibjps.sim.oracle import earliest_arrival
from ibjps.sim.world import MovingObstacle, World

NONE = np.empty((0, 2), np.int64)


def _room():
    b = np.ones((20, 48), bool)  # 12 x 5 m, 0.25 m cells
    b[1:-1, 1:-1] = False
    return ibjps.GridMap(b, resolution=0.25)


def test_an_empty_room_takes_the_straight_line_at_full_speed():
    world = World(_room(), NONE, ())
    t = earliest_arrival(world, (1.0, 2.5), (11.0, 2.5), radius_m=0.25, v_max=1.5, max_time_s=30.0)
    # 10 m less the 0.3 m tolerance at 1.5 m/s, give or take a sample cell (0.15 m) each end
    assert (9.7 - 0.3) / 1.5 - 0.2 <= t <= 9.7 / 1.5 + 0.2
    assert earliest_arrival(world, (1.0, 2.5), (11.0, 2.5), radius_m=0.25, v_max=1.5, max_time_s=5.0) is None


def test_an_obstacle_shuttling_wall_to_wall_delays_but_does_not_stop_an_omniscient_robot():
    ob = MovingObstacle((6.0, 0.625), (6.0, 4.375), 1.0, 0.25)
    free = earliest_arrival(World(_room(), NONE, ()), (1.0, 2.5), (11.0, 2.5), radius_m=0.25, v_max=1.5,
                            max_time_s=30.0)
    t = earliest_arrival(World(_room(), NONE, (ob,)), (1.0, 2.5), (11.0, 2.5), radius_m=0.25, v_max=1.5,
                         max_time_s=30.0)
    assert t is not None and t >= free


def test_an_obstacle_filling_the_only_corridor_makes_the_goal_unreachable():
    b = np.ones((12, 48), bool)  # a 1 m corridor from x = 0.25 to 11.75 m at y = 1.5 m
    b[5:9, 1:-1] = False
    grid = ibjps.GridMap(b, resolution=0.25)
    ob = MovingObstacle((4.0, 1.5), (8.0, 1.5), 0.8, 0.45)  # as wide as the corridor, never leaving it
    world = World(grid, NONE, (ob,))
    assert earliest_arrival(world, (1.0, 1.5), (11.0, 1.5), radius_m=0.25, v_max=1.5, max_time_s=60.0) is None
    # without it the way is open
    t = earliest_arrival(World(grid, NONE, ()), (1.0, 1.5), (11.0, 1.5), radius_m=0.25, v_max=1.5,
                         max_time_s=60.0)
    assert t == pytest.approx(9.7 / 1.5, abs=0.3)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="v_max"):
        earliest_arrival(World(_room(), NONE, ()), (1.0, 2.5), (11.0, 2.5), radius_m=0.25, v_max=0.0,
                         max_time_s=1.0)
    assert math.isfinite(earliest_arrival(World(_room(), NONE, ()), (1.0, 2.5), (1.1, 2.5), radius_m=0.25,
                                          v_max=1.5, max_time_s=1.0))
