"""The simulated world's laser (exact geometry, noise statistics, missing returns), its agents (apart from
each other and from walls), and the shape-correct collision judge."""

import math

import numpy as np
import pytest

import ibjps
from ibjps.sim.runner import _at_fault
from ibjps.sim.world import AGENT_STEP_S, REACTIVE, Agent, Laser, MovingObstacle, World

ROBOT = np.array([[0.0, 0.0, 0.25]])


def _open(n=30, res=0.1):
    return ibjps.GridMap(np.zeros((n, n), bool), resolution=res)


def test_exact_laser_meets_a_disc_and_a_square_on_their_surfaces():
    grid = ibjps.GridMap(np.zeros((200, 200), bool), resolution=0.1)  # 20 x 20 m
    disc = Agent(((10.0, 13.0), (10.0, 14.0)), radius_m=0.3)
    square = MovingObstacle((14.0, 10.0), (14.0, 12.0), 0.0, half_size_m=0.5)
    w = World(grid, moving=(disc, square), laser=Laser.exact(beams=360, range_m=8.0))
    _, end, hit = w.scan((10.0, 10.0, 0.0), 0.0)
    # beam 0 east to the square's face at x = 13.5; beam 90 north to the disc's surface at y = 12.7
    assert hit[0] and end[0] == pytest.approx((13.5, 10.0), abs=1e-9)
    assert hit[90] and end[90] == pytest.approx((10.0, 12.7), abs=1e-9)
    # an oblique beam to the disc: exactly at its radius from its centre
    for k in range(80, 101):
        if hit[k] and math.dist(end[k], (10.0, 10.0)) < 3.0:
            assert math.dist(end[k], (10.0, 13.0)) == pytest.approx(0.3, abs=1e-9)
    # beam 180 west reaches no wall within 8 m: no hit, reported at max range
    assert not hit[180] and end[180] == pytest.approx((2.0, 10.0), abs=1e-9)


def test_exact_laser_meets_a_wall_cell_on_its_face():
    b = np.zeros((10, 10), bool)
    b[:, 8] = True  # cells x = 8 span world x in [8, 9]
    w = World(ibjps.GridMap(b), laser=Laser.exact(beams=4, range_m=20.0))
    _, end, hit = w.scan((2.5, 5.5, 0.0), 0.0)
    assert hit.all() and end[0] == pytest.approx((8.0, 5.5), abs=1e-9)
    assert end[1, 1] == pytest.approx(10.0, abs=1e-9) and end[3, 1] == pytest.approx(0.0, abs=1e-9)
    # the old model, kept behind Laser.nudged(): 1 mm into the hit cell
    w = World(ibjps.GridMap(b), laser=Laser.nudged(beams=4, range_m=20.0))
    _, end, _ = w.scan((2.5, 5.5, 0.0), 0.0)
    assert end[0] == pytest.approx((8.001, 5.5), abs=2e-4) and w.known.world_to_cell(*end[0]) == (8, 4)


def test_range_noise_has_the_stated_mean_and_sigma_and_returns_go_missing_at_the_stated_rate():
    b = np.zeros((60, 60), bool)
    b[:, 45] = True  # a wall 2 m east of the robot (0.1 m cells: world x in [4.5, 4.6])
    grid = ibjps.GridMap(b, resolution=0.1)
    laser = Laser(beams=1, range_m=8.0, range_sigma_m=0.02, angle_sigma_rad=0.0, dropout=0.05)
    w = World(grid, laser=laser, seed=3)
    errs, missing = [], 0
    for _ in range(4000):
        _, end, hit = w.scan((2.5, 3.0, 0.0), 0.0)
        if hit[0]:
            errs.append(end[0, 0] - 4.5)
        else:
            missing += 1
            assert end[0] == pytest.approx((10.5, 3.0))  # a missing return is reported at max range
    errs = np.array(errs)
    assert abs(errs.mean()) < 0.002 and 0.018 < errs.std() < 0.022
    assert 0.04 < missing / 4000 < 0.06
    # the same seed repeats the same scans; another does not
    a = World(grid, laser=laser, seed=3).scan((2.5, 3.0, 0.0), 0.0)[1]
    assert np.array_equal(a, World(grid, laser=laser, seed=3).scan((2.5, 3.0, 0.0), 0.0)[1])


def test_angular_jitter_spreads_ranges_as_its_sigma_says_on_a_slanted_beam():
    b = np.zeros((100, 100), bool)
    b[:, 45] = True  # a wall at world x = 4.5, 2 m east of the robot
    las = Laser(beams=1, range_m=8.0, range_sigma_m=0.0, angle_sigma_rad=0.002, dropout=0.0)
    w = World(ibjps.GridMap(b, resolution=0.1), laser=las)
    theta = math.pi / 3  # 60 degrees off the wall's normal: r = d / cos(theta), dr/dtheta = d sin / cos^2
    r = [math.dist(w.scan((2.5, 2.0, theta), 0.0)[1][0], (2.5, 2.0)) for _ in range(2000)]
    expected = 2.0 * math.sin(theta) / math.cos(theta) ** 2 * 0.002
    assert np.mean(r) == pytest.approx(4.0, abs=0.003) and np.std(r) == pytest.approx(expected, rel=0.1)


def test_default_laser_is_noisy():
    las = Laser()
    assert (las.range_sigma_m, las.angle_sigma_rad, las.dropout, las.nudge_m) == (0.02, 0.002, 0.02, 0.0)
    with pytest.raises(ValueError):
        Laser(dropout=1.0)


def test_waypoint_agent_walks_its_route_there_and_back_with_pauses():
    ag = Agent(((0.5, 1.5), (2.5, 1.5)), radius_m=0.2, speeds_mps=(1.0,), pauses_s=(1.0,))
    w = World(_open(), moving=(ag,))
    assert w.positions(1.0)[0] == pytest.approx((1.5, 1.5), abs=1e-6)
    assert w.positions(2.5)[0] == pytest.approx((2.5, 1.5), abs=1e-6)  # arrived at 2 s, paused till 3 s
    assert w.positions(4.0)[0][0] == pytest.approx(1.5, abs=AGENT_STEP_S * 1.0 + 1e-6)
    # between two steps a position is interpolated
    assert w.positions(0.125)[0][0] == pytest.approx(0.625, abs=1e-9)


def test_agents_do_not_pass_through_each_other_or_walls():
    b = np.zeros((40, 40), bool)
    b[:, 0] = b[:, -1] = b[0, :] = b[-1, :] = True
    grid = ibjps.GridMap(b, resolution=0.1)  # a 4 x 4 m box with 0.1 m walls
    # head-on on one line, and two crossing it; one pushed towards the wall by its route
    agents = (Agent(((0.6, 2.0), (3.4, 2.0)), 0.3, (1.0,)), Agent(((3.4, 2.0), (0.6, 2.0)), 0.3, (1.0,)),
              Agent(((2.0, 0.5), (2.0, 3.5)), 0.25, (0.8,)), Agent(((1.0, 3.4), (3.0, 0.6)), 0.2, (1.2,)))
    w = World(grid, moving=agents)
    rads = np.array([a.radius_m for a in agents])
    for k in range(600):
        p = w.positions(k * AGENT_STEP_S)
        d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1]) - rads[:, None] - rads[None]
        np.fill_diagonal(d, np.inf)
        assert d.min() >= 0.0, k
        assert np.all(w.truth.clearance(p, cap_m=1.0) >= rads - 1e-9), k
    assert np.ptp(np.array(w._history)[:, 0, 0]) > 1.0  # they did move (deadlocks were broken)


def test_reactive_agents_avoid_each_other_walls_and_the_robot():
    b = np.zeros((80, 80), bool)
    b[:, 0] = b[:, -1] = b[0, :] = b[-1, :] = True
    b[38:42, 38:42] = True  # a pillar in the middle
    grid = ibjps.GridMap(b, resolution=0.1)
    goals = [(1.0, 1.0), (7.0, 7.0), (1.0, 7.0), (7.0, 1.0)]
    agents = tuple(Agent((goals[i], goals[(i + 2) % 4], goals[(i + 1) % 4]), 0.3, (1.0,), (0.0,), REACTIVE)
                   for i in range(4))
    w = World(grid, moving=agents)
    robot_xy, min_robot = np.array([4.0, 2.0]), np.inf
    for k in range(800):
        t = k * AGENT_STEP_S
        w.advance(t, AGENT_STEP_S, (*robot_xy, 0.0), (0.0, 0.0), 0.25)  # a robot standing in their way
        p = w.positions(t + AGENT_STEP_S)
        d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1]) - 0.6
        np.fill_diagonal(d, np.inf)
        assert d.min() >= 0.0 and np.all(w.truth.clearance(p, cap_m=1.0) >= 0.3 - 1e-9), k
        min_robot = min(min_robot, float(np.min(np.hypot(*(p - robot_xy).T)) - 0.55))
    assert min_robot > 0.0  # they kept off the robot (nothing stops them but their own avoiding)
    travelled = np.sum(np.hypot(*np.diff(np.array(w._history), axis=0).transpose(2, 0, 1)), axis=0)
    assert np.all(travelled > 10.0)  # and they kept going from goal to goal


def test_fresh_world_repeats_the_agents_motion():
    agents = (Agent(((0.5, 0.5), (2.5, 2.5)), 0.2, (1.0,), (0.0,), REACTIVE),
              Agent(((2.5, 2.5), (0.5, 0.5)), 0.2, (1.0,), (0.0,), REACTIVE))
    w = World(_open(), moving=agents)
    a = w.positions(6.0)
    assert np.array_equal(w.fresh().positions(6.0), a)


def test_the_judge_measures_every_shape_and_blames_the_robot_only_when_it_drives_into_it():
    grid = ibjps.GridMap(np.zeros((100, 100), bool), resolution=0.1)
    disc = Agent(((5.0, 5.0), (5.0, 6.0)), radius_m=0.3, speeds_mps=(0.0,))
    w = World(grid, moving=(disc,))
    gap, kind = w.clearance((4.0, 5.0, 0.0), ROBOT, 0.0)
    assert kind == "moving" and gap == pytest.approx(1.0 - 0.3 - 0.25)
    # diagonally off a square: the distance to its corner, not to its centre's box
    sq = MovingObstacle((5.0, 5.0), (5.0, 5.0), 0.0, half_size_m=0.3)
    w2 = World(grid, moving=(sq,))
    gap, _ = w2.clearance((4.0, 4.0, 0.0), ROBOT, 0.0)
    assert gap == pytest.approx(math.hypot(0.7, 0.7) - 0.25)
    # touching: driving at it is the robot's fault, backing away or turning in place is not
    pose = (5.0 - 0.54, 5.0, 0.0)
    assert _at_fault(w, pose, 0.5, 0.0, 0.0, ROBOT)
    assert not _at_fault(w, pose, -0.5, 0.0, 0.0, ROBOT)
    assert not _at_fault(w, pose, 0.0, 1.0, 0.0, ROBOT)
    # heading past the disc's centre but into its surface still counts, for a square too
    assert _at_fault(w, (5.0 - 0.54, 4.9, 0.3), 0.5, 0.0, 0.0, ROBOT)
    assert _at_fault(w2, (5.0, 5.0 - 0.54, math.pi / 2), 0.5, 0.0, 0.0, ROBOT)
    assert not _at_fault(w2, (5.0, 5.0 - 0.54, 0.0), 0.5, 0.0, 0.0, ROBOT)  # sliding along its side
