"""Simulation: the laser, the judge, and whole runs (empty map, paper30, replanning, edge cases)."""

import math

import numpy as np
import pytest

import ibjps
from ibjps.local import FourWheelDiffDrive, Navigator
from ibjps.sim.runner import simulate
from ibjps.sim.scenarios import paper30, random_scenario, scenario
from ibjps.sim.world import Laser, MovingObstacle, World


def empty_world(n=20, res=1.0):
    b = np.zeros((n, n), bool)
    return World(ibjps.GridMap(b, resolution=res))


def test_laser_ranges_match_geometry():
    b = np.zeros((10, 10), bool)
    b[:, 8] = True  # a wall: cells x = 8 span world x in [8, 9]
    w = World(ibjps.GridMap(b), laser=Laser.exact(beams=4, range_m=20.0))
    origin, end, hit = w.scan((2.5, 5.5, 0.0), 0.0)
    # beam 0 east hits the wall's face at x = 8; beam 1 north and beam 3 south reach the map edge; beam 2 west too
    assert hit.all()
    assert end[0] == pytest.approx((8.0, 5.5), abs=1e-9)
    assert end[1, 1] == pytest.approx(10.0, abs=1e-9) and end[3, 1] == pytest.approx(0.0, abs=1e-9)
    # the default laser is noisy but close: within 5 sigma of the range noise (and a missed return is at
    # max range with no hit)
    _, end, hit = World(ibjps.GridMap(b), laser=Laser(beams=4, range_m=20.0)).scan((2.5, 5.5, 0.0), 0.0)
    assert (hit[0] and abs(end[0, 0] - 8.0) < 0.1) or (not hit[0] and end[0, 0] == pytest.approx(22.5))


def test_laser_sees_moving_obstacles_where_they_are():
    ob = MovingObstacle((6.0, 5.0), (6.0, 9.0), speed_mps=1.0, half_size_m=0.5)
    assert ob.position(0.0) == (6.0, 5.0) and ob.position(2.0) == pytest.approx((6.0, 7.0))
    assert ob.position(5.0) == pytest.approx((6.0, 8.0))  # on its way back after turning at B
    assert ob.velocity(5.0) == pytest.approx((0.0, -1.0))
    w = World(ibjps.GridMap(np.zeros((12, 12), bool)), moving=(ob,), laser=Laser.exact(beams=1, range_m=20.0))
    _, end, hit = w.scan((2.0, 5.0, 0.0), 0.0)
    assert hit[0] and end[0, 0] == pytest.approx(5.5, abs=1e-9)
    gap, kind = w.clearance((4.75, 5.0, 0.0), FourWheelDiffDrive().collision_circles(), 0.0)
    assert kind == "moving" and gap == pytest.approx(5.5 - 4.75 - 0.25)


def test_reaches_the_goal_on_an_empty_map():
    r = simulate(empty_world(), (2.5, 2.5, 0.0), (16.5, 14.5))
    assert r.outcome == "reached" and r.collision_with == ""
    assert r.min_clearance_m >= 0.05 - 1e-9  # the safety margin is kept
    assert math.hypot(r.x[-1] - 16.5, r.y[-1] - 14.5) <= 0.3
    assert np.all(np.isfinite(r.v)) and np.all(np.abs(np.diff(r.v)) <= 1.5 * 0.05 + 1e-9)
    assert np.all(np.abs(r.wheels) <= FourWheelDiffDrive().max_wheel_vel + 1e-9)
    # Eq. (7) holds for the recorded wheel speeds
    lever = FourWheelDiffDrive().lever_m
    assert np.allclose(r.wheels[:, 0], r.v - r.w * lever) and np.allclose(r.wheels[:, 3], r.v + r.w * lever)


def test_coincident_start_and_goal_is_reached_at_once_without_nan():
    r = simulate(empty_world(), (5.5, 5.5, 1.0), (5.5, 5.5))
    assert r.outcome == "reached" and r.time_to_goal_s == 0.0 and r.travelled_m == 0.0
    assert all(math.isfinite(v) for v in (r.min_clearance_m, *r.x, *r.yaw))


def test_goal_heading_is_reached_by_turning_in_place():
    r = simulate(empty_world(), (5.5, 5.5, 0.0), (5.5, 5.5), goal_yaw=math.pi / 2)
    assert r.outcome == "reached" and abs(r.yaw[-1] - math.pi / 2) <= 0.2 + 1e-9


def test_unreachable_and_blocked_goals_end_the_run_with_a_reason():
    b = np.zeros((10, 10), bool)
    b[:, 5] = True
    w = World(ibjps.GridMap(b))
    r = simulate(w, (2.5, 2.5, 0.0), (8.5, 8.5))
    assert r.outcome == "aborted" and "unreachable" in r.reason
    r = simulate(w, (2.5, 2.5, 0.0), (5.5, 2.5))
    assert r.outcome == "aborted" and "inside an obstacle" in r.reason
    r = simulate(w, (2.5, 2.5, 0.0), (50.0, 2.5))
    assert r.outcome == "aborted" and "off the map" in r.reason


def test_an_unknown_obstacle_on_the_path_makes_it_replan():
    b = np.zeros((15, 20), bool)
    b[4:15, 10] = True  # a wall with a gap at the top (rows 0-3)
    b[0:2, 10] = True
    grid = ibjps.GridMap(b)
    # the gap is rows 2-3; close it with an unknown obstacle the robot only sees on the way
    w = World(grid, unknown_cells=np.array([[10, 2], [10, 3]]))
    w2 = World(grid)
    start, goal = (2.5, 2.5, 0.0), (17.5, 2.5)
    assert simulate(w2, start, goal).outcome == "reached"
    r = simulate(w, start, goal, max_time_s=40)
    # the only way is shut: the robot senses it, finds no way round, recovers, and gives up without touching it
    assert r.outcome == "aborted" and "no way around the sensed obstacles" in r.reason
    assert r.collision_with == "" and r.min_clearance_m > 0
    # an unknown obstacle in open space is driven round after a replan
    b = np.zeros((15, 30), bool)
    grid = ibjps.GridMap(b)
    nav = Navigator(grid)
    w = World(grid, unknown_cells=np.array([[15, 7], [15, 8], [15, 6]]))
    r = simulate(w, (2.5, 7.5, 0.0), (27.5, 7.5), navigator=nav)
    assert r.outcome == "reached" and r.replans >= 1 and r.min_clearance_m >= 0
    assert len(r.paths) == r.replans + 1


def test_paper30_reaches_the_goal_without_collision():
    sc = paper30()
    assert len(sc.unknown_cells) == 2 and len(sc.moving) == 1
    r = simulate(sc.world(), sc.start_pose, sc.goal_xy, max_time_s=sc.max_time_s)
    assert r.outcome == "reached", r.reason
    assert r.min_clearance_m >= 0 and r.replans >= 1


def test_random_scenarios_are_reproducible_and_valid():
    a, b = random_scenario(5), random_scenario(5)
    assert a.grid.name == b.grid.name and np.array_equal(a.unknown_cells, b.unknown_cells)
    assert a.moving == b.moving and a.start_pose == b.start_pose
    assert 1 <= len(a.unknown_cells) <= 4 and 1 <= len(a.moving) <= 3
    truth = a.world().truth.blocked
    gx, gy = a.grid.world_to_cell(*a.goal_xy)
    assert not truth[gy, gx]
    for ob in a.moving:
        assert ob.speed_mps <= 1.5 + 1e-9
    with pytest.raises(ValueError, match="unknown scenario"):
        scenario("nope")


def test_moving_obstacles_of_random_scenarios_never_pass_through_each_other():
    # seeds 5000 and 5044 once put two squares on one track, where the laser sees one body that is two
    times = np.arange(0.0, 120.0, 0.05)
    pairs = 0
    for seed in range(5000, 5100):
        moving = random_scenario(seed).moving
        where = [np.array([ob.position(t) for t in times]) for ob in moving]
        for i in range(len(moving)):
            for j in range(i + 1, len(moving)):
                reach = moving[i].half_size_m + moving[j].half_size_m
                apart = np.abs(where[i] - where[j]).max(axis=1) >= reach
                assert apart.all(), (seed, i, j, float(times[np.argmin(apart)]))
                pairs += 1
    assert pairs >= 100  # most scenarios have two or three moving obstacles: the check ran


def test_a_run_repeats_exactly_and_its_summary_is_json_safe():
    import json

    # the laser's noise is seeded by the world: the same world twice drives the same way, another seed not
    b = np.zeros((12, 12), bool)
    b[3:9, 6] = True
    runs = [simulate(World(ibjps.GridMap(b), seed=s), (1.5, 6.5, 0.0), (10.5, 6.5)) for s in (4, 4)]
    assert runs[0].outcome == "reached"
    assert np.array_equal(runs[0].x, runs[1].x) and np.array_equal(runs[0].v, runs[1].v)
    scans = [World(ibjps.GridMap(b), seed=s).scan((1.5, 6.5, 0.0), 0.0)[1] for s in (4, 4, 5)]
    assert np.array_equal(scans[0], scans[1]) and not np.array_equal(scans[0], scans[2])
    doc = json.loads(json.dumps(runs[0].summary()))
    assert doc["outcome"] == "reached" and doc["time_to_goal_s"] == pytest.approx(runs[0].time_to_goal_s, abs=1e-3)
