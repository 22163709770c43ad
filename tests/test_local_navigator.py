"""The navigator through its public behaviour: forward-only progress, the radius-aware global path, map
updates, failure with a reason, and moving obstacles met with the tracker, the predictor, the time-indexed
DWA and the wait-or-go-round decision -- in worlds with a noisy exact-surface laser."""

import math

import numpy as np

import ibjps
from ibjps.local import LocalMap, Navigator, resample_polyline
from ibjps.local.params import DWAParams
from ibjps.local.path_follow import PathFollower
from ibjps.sim.runner import simulate
from ibjps.sim.world import Agent, World


def _corridor(x_lo: int, x_hi: int, height: int = 16) -> ibjps.GridMap:
    """1 m cells: a corridor from x = x_lo to x_hi (m) from y = 1 m to height - 1."""
    b = np.ones((height, x_hi + 2), bool)
    for y in range(1, height - 1):
        b[height - 1 - y, x_lo:x_hi] = False
    return ibjps.GridMap(b, resolution=1.0)


def _hall(doors, res=0.1, w_m=12.0, h_m=8.0, wall_x_m=6.0):
    """A hall at ``res`` m cells with a 0.2 m wall across it at x = ``wall_x_m`` and doorways (y_lo, y_hi) in it."""
    W, H = int(round(w_m / res)), int(round(h_m / res))
    b = np.zeros((H, W), bool)
    b[0, :] = b[-1, :] = True
    b[:, 0] = b[:, -1] = True
    x0 = int(round(wall_x_m / res))
    b[:, x0:x0 + 2] = True
    for lo, hi in doors:  # rows count from the top: y = (H - row - 0.5) * res
        b[H - int(round(hi / res)):H - int(round(lo / res)), x0:x0 + 2] = False
    return ibjps.GridMap(b, resolution=res)


def test_progress_along_the_path_never_goes_back():
    grid = ibjps.maps.bundled("complex30")
    nav = Navigator(grid)
    seen = []
    orig = nav.step

    def step(*a, **k):
        cmd = orig(*a, **k)
        if nav.follower is not None:
            seen.append((nav.follower.i, id(nav.path)))
        return cmd

    nav.step = step
    s, g = ibjps.maps.default_query("complex30")
    r = simulate(World(grid), (*grid.cell_to_world(*s), math.pi / 2), grid.cell_to_world(*g), navigator=nav)
    assert r.outcome == "reached"
    assert len(seen) > 100
    for (i0, p0), (i1, p1) in zip(seen[:-1], seen[1:], strict=True):
        assert p0 != p1 or i1 >= i0


def test_resample_polyline_bounds_the_spacing_and_keeps_the_corners():
    pts = resample_polyline([[0, 0], [10, 0], [10, 3]], 0.5)
    assert np.all(np.hypot(*np.diff(pts, axis=0).T) <= 0.5 + 1e-12)
    assert any(np.allclose(p, [10, 0]) for p in pts) and np.allclose(pts[-1], [10, 3])


def test_the_global_path_keeps_the_robot_radius_on_a_fine_map():
    b = np.zeros((60, 80), bool)
    b[20:60, 40:42] = True  # a wall with a gap above it; 0.1 m cells, a robot of 0.25 m
    grid = ibjps.GridMap(b, resolution=0.1)
    nav = Navigator(grid)
    assert nav.set_goal(grid.cell_to_world(60, 50), (*grid.cell_to_world(20, 50), 0.0))
    clearance = LocalMap(grid).clearance(nav.global_path_xy[1:-1])
    assert clearance.min() >= nav.robot.robot_radius + nav.params.safety_margin - 1e-9
    r = simulate(World(grid), (*grid.cell_to_world(20, 50), 0.0), grid.cell_to_world(60, 50), navigator=nav)
    assert r.outcome == "reached" and r.min_clearance_m >= nav.params.safety_margin - 1e-9


def test_a_new_map_replans_the_active_goal():
    grid = ibjps.GridMap(np.zeros((10, 20), bool))
    nav = Navigator(grid)
    pose = (1.5, 5.5, 0.0)
    assert nav.set_goal((18.5, 5.5), pose)
    straight = len(nav.history)
    b = np.zeros((10, 20), bool)
    b[2:10, 10] = True
    assert nav.update_map(grid.replace(blocked=b), pose)
    assert len(nav.history) == straight + 1
    assert np.all(LocalMap(grid.replace(blocked=b)).clearance(nav.global_path_xy) > 0)
    b[:, 10] = True
    assert not nav.update_map(grid.replace(blocked=b), pose)


def test_a_robot_that_cannot_move_fails_with_a_reason():
    grid = ibjps.GridMap(np.zeros((10, 10), bool))
    nav = Navigator(grid)
    pose = (1.5, 1.5, 0.0)
    assert nav.set_goal((8.5, 8.5), pose)
    states = set()
    for k in range(2000):  # the base never moves, whatever it is told
        cmd = nav.step(pose, (0.0, 0.0), t=k * 0.05)
        states.add(cmd.state)
        if cmd.state == "failed":
            break
    assert cmd.state == "failed" and "stuck after" in cmd.reason and "recovering" in states
    assert (cmd.v, cmd.w) == (0.0, 0.0)


def test_bad_poses_and_goals_are_answered_not_raised():
    nav = Navigator(ibjps.GridMap(np.zeros((5, 5), bool)))
    assert not nav.set_goal((float("nan"), 1.0), (1.5, 1.5, 0.0)) and "finite" in nav.reason
    assert nav.set_goal((3.5, 3.5), (1.5, 1.5, 0.0))
    cmd = nav.step((float("nan"), 1.5, 0.0), (0.4, 0.0))
    assert math.isfinite(cmd.v) and cmd.v < 0.4 and "not finite" in cmd.reason



def test_aiming_past_the_goal_ends_the_approach_sooner_and_stops_inside_the_tolerance(monkeypatch):
    # aimed at the goal itself, the best DWA trajectory is the constant twist that ends on it, v = d / sim_time:
    # the speed decays exponentially and the last metre takes seconds
    w = World(ibjps.GridMap(np.zeros((20, 20), dtype=bool), resolution=1.0))
    params = DWAParams()
    past = simulate(w.fresh(), (2.5, 10.5, 0.0), (17.5, 10.5), params=params, max_time_s=60)
    monkeypatch.setattr(PathFollower, "past_goal", lambda self, *a, **k: None)
    at = simulate(w.fresh(), (2.5, 10.5, 0.0), (17.5, 10.5), params=params, max_time_s=60)
    assert past.outcome == at.outcome == "reached"
    assert past.time_to_goal_s < at.time_to_goal_s - 1.0, (past.time_to_goal_s, at.time_to_goal_s)
    # it enters the tolerance circle slowly enough to brake to a stop inside it
    v = float(past.v[-1])
    robot = Navigator(w.known).robot
    assert 0.0 < robot.stopping_distance(v) < params.xy_goal_tolerance, v


def test_with_a_wall_close_behind_the_goal_the_robot_aims_past_it_as_far_as_it_sees():
    # the full 2 x tolerance beyond this goal is 0.2 m from the wall behind it, closer than the robot's
    # radius: the carrot is half that distance past the goal
    b = np.zeros((20, 20), dtype=bool)
    b[:, 19] = True  # a wall from x = 19 m
    grid = ibjps.GridMap(b, resolution=1.0)
    params, goal = DWAParams(), (18.2, 10.5)
    nav = Navigator(grid, params=params)
    assert nav.set_goal(goal, (10.5, 10.5, 0.0))
    past = nav.follower.past_goal(nav.local_map, 16.2, 10.5, goal, params.xy_goal_tolerance)
    assert past is not None and np.allclose(past, (goal[0] + params.xy_goal_tolerance, goal[1])), past
    r = simulate(World(grid), (10.5, 10.5, 0.0), goal, params=params, max_time_s=60)
    assert r.outcome == "reached" and r.min_clearance_m > 0.0


def test_a_robot_stopped_at_its_safety_margin_beside_a_corner_drives_on():
    # the robot stands 0.30 m (radius 0.25 + margin 0.05) above a wall's top face, just right of its corner,
    # the path going left round the corner and down; 0.27 m from the wall it is inside its margin
    grid = ibjps.maps.bundled("complex30")
    for y in (14.27, 14.30):
        r = simulate(World(grid), (21.18, y, -2.9), (20.5, 10.5), max_time_s=30.0)
        assert r.outcome == "reached", (y, r.outcome, r.reason)
        assert r.min_clearance_m > 0.0


def test_a_way_closed_at_the_start_only_by_sensed_cells_is_planned_on_the_known_map():
    # what the laser sees at the start closes the one way to the goal; the known map has a way: the robot
    # plans it, and the cells are dealt with on the way (here they are gone when it gets there)
    grid = _corridor(3, 5, 24)  # 2 m wide, y 1-23 m
    pose, goal = (4.0, 2.0, math.pi / 2), (4.0, 22.0)
    nav = Navigator(grid)
    nav.local_map.mark_points([(3.5, 14.5), (4.5, 14.5)])  # across the corridor, beyond the laser's 8 m
    assert nav.set_goal(goal, pose), nav.reason
    assert nav.state == "driving" and nav.path_blocked()
    r = simulate(World(grid), pose, goal, navigator=nav, max_time_s=60.0)
    assert r.outcome == "reached", (r.outcome, r.reason)
    # the known map closed: still a clear failure, with its reason
    b = _corridor(3, 5, 24).blocked.copy()
    b[9, :] = True
    closed = Navigator(ibjps.GridMap(b, resolution=1.0))
    closed.local_map.mark_points([(3.5, 4.5)])
    assert not closed.set_goal(goal, pose) and "unreachable" in closed.reason


def test_an_unknown_box_seen_with_a_noisy_laser_is_static_and_driven_round():
    # 0.1 m cells, a 0.6 m box on the straight way, not on the known map; the laser reports exact surface
    # ranges plus noise (the simulator's default): the box must not become a moving track, and the robot
    # goes round it without dithering
    grid = _hall([(0.5, 7.5)], wall_x_m=11.0)  # a "wall" with one 7 m doorway: an open hall
    box = [(x, y) for x in range(50, 56) for y in range(37, 43)]
    world = World(grid, np.array(box), (), seed=3)
    nav = Navigator(grid)
    moving_steps = 0
    orig = nav.step

    def step(*a, **k):
        nonlocal moving_steps
        cmd = orig(*a, **k)
        moving_steps += bool(nav.moving)
        return cmd

    nav.step = step
    r = simulate(world, (1.5, 4.0, 0.0), (10.0, 4.0), navigator=nav, max_time_s=40.0)
    assert r.outcome == "reached", (r.outcome, r.reason)
    assert moving_steps == 0
    assert r.time_to_goal_s < 15.0 and r.min_clearance_m > 0.0


def test_the_robot_yields_to_a_person_crossing_its_way_and_goes_on():
    # a person walks across the robot's straight way at 1 m/s just as the robot gets there: the DWA, scoring
    # trajectories against the predicted positions at the same times, slows or swerves -- no rule says so
    grid = _hall([(0.5, 7.5)], wall_x_m=11.0)
    person = Agent(((6.0, 0.6), (6.0, 7.4)), radius_m=0.3, speeds_mps=(1.0,), pauses_s=(0.0,))
    for seed in (1, 2, 3):
        world = World(grid, np.empty((0, 2), np.int64), (person,), seed=seed)
        r = simulate(world, (1.5, 4.0, 0.0), (10.5, 4.0), max_time_s=40.0)
        assert r.outcome == "reached", (seed, r.outcome, r.reason)
        assert r.min_clearance_m > 0.0


def test_a_person_standing_in_one_doorway_is_gone_round_through_the_other():
    # two doorways; a person steps into the near one before the robot gets there and stands there. Waiting
    # never pays within the prediction's horizon (a standing obstacle), the way through the far doorway does
    grid = _hall([(3.4, 4.6), (6.4, 7.6)])
    person = Agent(((6.9, 4.0), (6.1, 4.0)), radius_m=0.3, speeds_mps=(0.8,), pauses_s=(60.0,))
    world = World(grid, np.empty((0, 2), np.int64), (person,), seed=1)
    nav = Navigator(grid)
    r = simulate(world, (2.0, 4.0, 0.0), (10.0, 4.0), navigator=nav, max_time_s=60.0)
    assert r.outcome == "reached", (r.outcome, r.reason)
    assert r.min_clearance_m > 0.0
    # it went through the far doorway, and did not stand long at the near one
    at_wall = np.abs(r.x - 6.1) < 0.3
    assert np.all(r.y[at_wall] > 6.0), r.y[at_wall]
    assert r.time_to_goal_s < 30.0, r.time_to_goal_s


def test_with_one_doorway_the_robot_waits_for_the_person_standing_in_it():
    # a person stands 6 s in the one doorway, then walks on: waiting is all there is; the robot neither fails
    # nor collides, and goes through once the person has gone
    grid = _hall([(3.4, 4.6)])
    person = Agent(((6.9, 4.0), (6.1, 4.0), (9.0, 1.5)), radius_m=0.3, speeds_mps=(0.8,), pauses_s=(6.0, 30.0))
    world = World(grid, np.empty((0, 2), np.int64), (person,), seed=1)
    r = simulate(world, (2.0, 4.0, 0.0), (10.0, 4.0), max_time_s=60.0)
    assert r.outcome == "reached", (r.outcome, r.reason)
    assert r.min_clearance_m > 0.0
