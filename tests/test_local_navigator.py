"""The navigator: forward-only progress, the radius-aware global path, map updates, failure with a reason."""

import math

import numpy as np
import pytest

import ibjps
from ibjps.local import LocalMap, Navigator, densify
from ibjps.local.costmap import _pt_seg
from ibjps.local.tracker import TURN_CONFIRM
from ibjps.sim.runner import simulate
from ibjps.sim.world import World


def test_densify_bounds_the_spacing_and_keeps_the_corners():
    pts = densify([[0, 0], [10, 0], [10, 3]], 0.5)
    assert np.all(np.hypot(*np.diff(pts, axis=0).T) <= 0.5 + 1e-12)
    assert any(np.allclose(p, [10, 0]) for p in pts) and np.allclose(pts[-1], [10, 3])


def test_progress_along_the_path_never_goes_back():
    grid = ibjps.maps.bundled("complex30")
    nav = Navigator(grid)
    seen = []
    orig = nav.step

    def step(*a, **k):
        cmd = orig(*a, **k)
        seen.append((nav._i, id(nav.path)))
        return cmd

    nav.step = step
    s, g = ibjps.maps.default_query("complex30")
    r = simulate(World(grid), (*grid.cell_to_world(*s), math.pi / 2), grid.cell_to_world(*g), navigator=nav)
    assert r.outcome == "reached"
    for (i0, p0), (i1, p1) in zip(seen[:-1], seen[1:], strict=True):
        assert p0 != p1 or i1 >= i0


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


def _corridor_and_a_way_round():
    """0.5 m cells: a 2 m corridor (y 7.5-9.5 m, x 8-18 m) between two blocks, 1 m bands along the map's
    edges as the long way round."""
    b = np.zeros((32, 60), bool)
    b[2:13, 16:36] = True
    b[17:30, 16:36] = True
    return ibjps.GridMap(b, resolution=0.5)


def _in_corridor(xy):
    return (xy[:, 0] > 8.0) & (xy[:, 0] < 18.0) & (xy[:, 1] > 7.5) & (xy[:, 1] < 9.5)


def test_after_waiting_for_a_shuttling_obstacle_the_robot_plans_around_its_line():
    from ibjps.local import DWAParams
    from ibjps.sim.world import MovingObstacle
    from test_local_tracker import DT, faces

    grid = _corridor_and_a_way_round()
    ob = MovingObstacle((8.6, 8.5), (17.4, 8.5), 1.0, 0.3)  # along the corridor, never leaving it
    for timeout, plans_round in ((8.0, True), (0.0, False)):
        nav = Navigator(grid, params=DWAParams(moving_wait_timeout=timeout, moving_wait_round_trips=0.0))
        pose = (3.0, 8.5, 0.0)
        assert nav.set_goal((27.0, 8.5), pose)
        assert _in_corridor(nav.global_path_xy).any()  # the short way first
        for k in range(int(20.0 / DT)):  # the tracker watches it shuttle (both ends seen)
            nav.tracker.update(faces(ob, k * DT), k * DT)
        assert len(nav.tracker.lanes()) == 1
        remaining = float(nav.path.s[-1])
        nav.t = 20.0
        assert not nav._wait_for_moving(pose, True, remaining)  # the wait starts
        nav.t = 20.0 + 0.5 * timeout
        assert not nav._wait_for_moving(pose, True, remaining)  # not long enough
        nav.t = 20.0 + timeout + 0.1
        assert nav._wait_for_moving(pose, True, remaining) == plans_round
        assert _in_corridor(nav.global_path_xy).any() != plans_round
    # waiting right at the lane's end, inside the cells it covers: the way round starts by backing away. The
    # obstacle turns 0.2 m nearer the corridor's mouth here, so that its lane (0.62 m about its centre's
    # line) covers the cell behind the robot too
    near = (7.7, 8.5)
    ob = MovingObstacle((8.4, 8.5), (17.4, 8.5), 1.0, 0.3)
    nav = Navigator(grid, params=DWAParams(moving_wait_timeout=8.0, moving_wait_round_trips=0.0))
    assert nav.set_goal((27.0, 8.5), near)
    for k in range(int(20.0 / DT)):
        nav.tracker.update(faces(ob, k * DT), k * DT)
    cx, cy = nav.grid.world_to_cell(*near)
    assert nav._lane_cells()[cy, cx - 1:cx + 2].all()  # the lane covers the robot and the cells beside
    nav.t = 20.0
    assert not nav._wait_for_moving(near, True, remaining)
    nav.t = 28.1
    assert nav._wait_for_moving(near, True, remaining)
    assert not _in_corridor(nav.global_path_xy).any()
    # progress while waiting restarts the timer: no replan
    nav = Navigator(grid, params=DWAParams(moving_wait_timeout=8.0))
    assert nav.set_goal((27.0, 8.5), pose)
    for k in range(int(20.0 / DT)):
        nav.tracker.update(faces(ob, k * DT), k * DT)
    for k in range(20):
        nav.t = 20.0 + k
        assert not nav._wait_for_moving(pose, True, remaining - k)


def test_waiting_at_a_slow_shuttle_the_robot_gives_it_a_round_trip_before_going_round():
    # the obstacle takes about 19 s there and back along the corridor, more than the 8 s timeout: a gap (had
    # there been one) comes once per round trip, so the robot waits that long before it plans round
    from ibjps.local import DWAParams
    from ibjps.sim.world import MovingObstacle
    from test_local_tracker import DT, faces

    grid = _corridor_and_a_way_round()
    near = (7.7, 8.5)  # at the corridor's mouth, 0.7 m from the lane's end
    ob = MovingObstacle((8.4, 8.5), (17.4, 8.5), 1.0, 0.3)
    assert DWAParams().moving_wait_round_trips == 1.0
    for params in (DWAParams(), DWAParams(moving_wait_round_trips=2.0), DWAParams(moving_wait_round_trips=0.0)):
        nav = Navigator(grid, params=params)
        assert nav.set_goal((27.0, 8.5), near)
        for k in range(int(20.0 / DT)):
            nav.tracker.update(faces(ob, k * DT), k * DT)
        ((*_, trip),) = nav.tracker.lane_round_trips()
        assert 16.0 < trip < 22.0  # 2 x (9 m + the turning margins) at about 1 m/s
        remaining = float(nav.path.s[-1])
        nav.t = 20.0
        assert not nav._wait_for_moving(near, True, remaining)  # the wait starts
        nav.t = 28.1
        wait = params.moving_wait_round_trips * trip
        assert nav._wait_for_moving(near, True, remaining) == (wait < 8.1)
        if wait >= 8.1:
            nav.t = 20.0 + wait - 0.5
            assert not nav._wait_for_moving(near, True, remaining)
            nav.t = 20.0 + wait + 0.1
            assert nav._wait_for_moving(near, True, remaining)
        assert not _in_corridor(nav.global_path_xy).any()  # round the lane


def _junction_below_a_lane():
    """1 m cells: a corridor along y = 6-7 m (x 1-9 m), a pocket above its right part (y 7-8 m, x 6-9 m) where
    an obstacle shuttles, and the only way on, down from x 6-7 m to the goal at (6.5, 1.5)."""
    b = np.ones((12, 12), bool)
    for x, y in [(x, 6) for x in range(1, 9)] + [(x, 7) for x in range(6, 9)] + [(6, y) for y in range(1, 6)]:
        b[11 - y, x] = False
    return ibjps.GridMap(b, resolution=1.0)


def test_a_plan_round_the_lanes_joins_the_robot_to_its_start_without_cutting_a_wall(monkeypatch):
    # The robot waits at the corridor's corner, in the cells of the lane above it: a plan that keeps off
    # the lanes starts at the nearest cell outside them, the one at (6.5, 5.5), diagonally across the
    # corner of the wall at (6, 6). The straight line to it passes 0.1 m from that corner, and a robot told to follow it
    # stood there until its recoveries ran out (seeds 3067 and 15074 of the suite). The way to the start
    # must go round the corner, through the junction the lane's edge covers.
    from ibjps.sim.world import MovingObstacle
    from test_local_tracker import DT, faces

    grid = _junction_below_a_lane()
    ob = MovingObstacle((6.4, 7.05), (7.6, 7.05), 0.8, 0.3)
    pose = (5.88, 6.3, -0.85)
    gaps = {}
    for lead_in in (True, False):
        if not lead_in:
            monkeypatch.setattr(Navigator, "_lead_in", lambda self, pose, start, base: None)
        nav = Navigator(grid)
        assert nav.set_goal((6.5, 1.5), pose)
        for k in range(int(20.0 / DT)):
            nav.tracker.update(faces(ob, k * DT), k * DT)
        nav.t = 20.0
        lanes = nav._lane_cells()
        assert lanes[11 - 6, 5] and not lanes[11 - 5, 6]  # the robot's cell is in the lane, the exit is not
        nav._avoid_lanes = True
        assert nav._replan(pose, around_lanes_only=True)
        assert tuple(nav.path.waypoints[0]) == grid.world_to_cell(6.5, 5.5)  # the plan proper starts outside
        xy = densify(nav.global_path_xy, 0.02)
        assert np.allclose(xy[0], pose[:2])
        gaps[lead_in] = float(LocalMap(grid).clearance(xy).min())
    assert gaps[True] >= nav.robot.outer_radius_m > 0.15 > gaps[False], gaps


def test_the_robot_gets_across_a_lane_an_obstacle_shuttles_along_wall_to_wall():
    # a 12 x 5 m room; a square shuttles across it at 1 m/s, from wall to wall, so there is no way round:
    # the robot must wait and then cross while the obstacle is at the far end. The classic DWA (constant
    # twists only) cannot plan "accelerate through the gap" from a standstill; with ramp samples the robot
    # gets across once it has seen the obstacle turn at both ends twice (two phases of the obstacle,
    # measured at 2ca8ff8: reached in 24.75 and 24.5 s). Since a shuttle between settled turning points is no
    # longer predicted to turn aside (2026-12-18), the classic DWA sometimes finds a constant twist through
    # the gap that is left, late: it times out at the first phase and arrives at 39.65 s at the second
    # (before that change, it timed out at both)
    from ibjps.local import DWAParams
    from ibjps.sim.world import MovingObstacle

    blocked = np.ones((20, 48), bool)
    blocked[1:-1, 1:-1] = False
    grid = ibjps.GridMap(blocked, resolution=0.25)
    for phase in (0.0, 3.5):
        ob = MovingObstacle((6.0, 0.625), (6.0, 4.375), 1.0, 0.25, phase)
        world = World(grid, np.empty((0, 2), np.int64), (ob,))
        arrival = []
        for ramps in (6, 0):
            r = simulate(world, (1.0, 2.5, 0.0), (11.0, 2.5), params=DWAParams(ramp_vx_samples=ramps),
                         max_time_s=40.0)
            arrival.append(r.time_to_goal_s if r.outcome == "reached" else math.inf)
        assert arrival[0] < 35.0 and arrival[1] > arrival[0] + 10.0, (phase, arrival)


def test_stopped_at_a_corner_beside_a_moving_obstacle_the_watchdog_still_runs():
    # found in the suite (seed 5084): the robot stopped 0.30 m below a wall's corner, facing past it, where
    # every trajectory forward grazes its safety margin, while an obstacle shuttled by 1.9 m away. Waiting
    # for a moving obstacle restarts the watchdog, so it stood there until the timeout (190 s). Now only a
    # moving obstacle that holds the robot up counts; here none does, and the recoveries free it
    from ibjps import maps
    from ibjps.sim.world import MovingObstacle

    ob = MovingObstacle((37.42, 22.72), (43.54, 21.70), 1.29, 0.31, 1.12)
    world = World(maps.bundled("complex50"), np.empty((0, 2), np.int64), (ob,))
    r = simulate(world, (43.0615, 23.6973, 2.6597), (41.5, 28.5), max_time_s=40.0)
    assert r.outcome == "reached", (r.outcome, r.reason, r.travelled_m)


def test_passing_a_blind_side_street_the_robot_slows_down_enough_to_stop():
    # complex50's corridor at y = 45.5 runs under a wall block (x 25-30, y 46-48); a side street at x = 24
    # crosses it just past the block's end. An obstacle shuttles down the street, hidden by the block until
    # it comes out (seed 9089 of the suite: at full speed the robot first saw it 2.3 m away and ran into it)
    from ibjps import maps
    from ibjps.local.params import DWAParams
    from ibjps.sim.world import MovingObstacle

    grid = maps.bundled("complex50")
    blind = {}
    assert DWAParams().occluded_obstacle_vel == 0.0  # off by default (docs/local-planning.md says why)
    for name, params in (("limited", DWAParams(occluded_obstacle_vel=1.5)), ("unlimited", DWAParams())):
        for phase in (1.5, 2.5):
            ob = MovingObstacle((24.0, 48.6), (24.0, 44.3), 1.2, 0.25, phase)
            world = World(grid, np.empty((0, 2), np.int64), (ob,))
            r = simulate(world, (33.5, 45.5, math.pi), (17.5, 45.5), params=params, max_time_s=73.0)
            corner = (r.x > 25.0) & (r.x < 26.0) & (np.abs(r.y - 45.5) < 0.6)
            blind[name, phase] = (r.outcome, r.robot_at_fault, float(np.max(np.abs(r.v[corner]), initial=0.0)))
    # without the limit the robot passes the corner at full speed. (It used to run into the obstacle then;
    # now a track that comes into view on the line of one lost from sight counts as moving from its first
    # scan, and that 0.15 s earlier the robot gets out of its way.)
    assert blind["unlimited", 2.5][2] > 1.4, blind
    assert not any(fault for _, fault, _ in blind.values()), blind
    # with it, the robot gets through both times; where it came past the block's end, it came slowly
    assert [blind["limited", phase][0] for phase in (1.5, 2.5)] == ["reached", "reached"], blind
    assert 0.0 < blind["limited", 1.5][2] < 1.2, blind


def test_aiming_past_the_goal_ends_the_approach_sooner_and_stops_inside_the_tolerance(monkeypatch):
    # aimed at the goal itself, the best DWA trajectory is the constant twist that ends on it, v = d / sim_time:
    # the speed decays exponentially and the last metre takes seconds
    from ibjps.local.params import DWAParams

    w = World(ibjps.GridMap(np.zeros((20, 20), dtype=bool), resolution=1.0), np.empty((0, 2), np.int64), ())
    params = DWAParams()
    past = simulate(w, (2.5, 10.5, 0.0), (17.5, 10.5), params=params, max_time_s=60)
    monkeypatch.setattr(Navigator, "_past_goal", lambda self, x, y, margin=0.0: None)
    at = simulate(w, (2.5, 10.5, 0.0), (17.5, 10.5), params=params, max_time_s=60)
    assert past.outcome == at.outcome == "reached"
    assert past.time_to_goal_s < at.time_to_goal_s - 1.0, (past.time_to_goal_s, at.time_to_goal_s)
    # it enters the tolerance circle slowly enough to brake to a stop inside it
    v = float(past.v[-1])
    robot = Navigator(w.known).robot
    assert 0.0 < robot.stopping_distance(v) < params.xy_goal_tolerance, v


def test_with_a_wall_close_behind_the_goal_the_robot_aims_past_it_as_far_as_it_sees(monkeypatch):
    # the full 2 x tolerance beyond this goal is 0.2 m from the wall behind it, closer than the robot's
    # radius: the robot aims at half that distance past the goal instead of at the goal (seed 3067 of the
    # suite timed out crawling towards a goal half a metre from the map's edge)
    from ibjps.local.params import DWAParams

    b = np.zeros((20, 20), dtype=bool)
    b[:, 19] = True  # a wall from x = 19 m
    w = World(ibjps.GridMap(b, resolution=1.0), np.empty((0, 2), np.int64), ())
    params, goal = DWAParams(), (18.2, 10.5)
    nav = Navigator(w.known, params=params)
    assert nav.set_goal(goal, (10.5, 10.5, 0.0))
    past = nav._past_goal(16.2, 10.5)
    assert past is not None and np.allclose(past, (goal[0] + params.xy_goal_tolerance, goal[1])), past
    aimed = simulate(w, (10.5, 10.5, 0.0), goal, params=params, max_time_s=60)
    monkeypatch.setattr(Navigator, "_past_goal", lambda self, x, y, margin=0.0: None)
    at = simulate(w, (10.5, 10.5, 0.0), goal, params=params, max_time_s=60)
    assert aimed.outcome == at.outcome == "reached"
    assert aimed.time_to_goal_s < at.time_to_goal_s - 0.5, (aimed.time_to_goal_s, at.time_to_goal_s)
    assert aimed.min_clearance_m > 0.0


def test_an_unknown_static_obstacle_beside_a_moving_one_is_never_taken_for_a_moving_one():
    # As the robot drives past an unknown static cell, the faces its laser lights change and the centroid of
    # the hits jumps: the tracker alone takes it for a moving obstacle about a metre wide. A real one shuttles
    # close by (not close enough for their hits to join), so cells seen free lie within that metre. Only the
    # points on something that moved where free space was seen make a moving obstacle (measured before this
    # rule: the phantom in 125 of 300 steps, and seeds 1067, 1068, 1070 and 5068 of the suite timed out
    # evading it).
    from ibjps.sim.world import MovingObstacle

    blocked = np.zeros((9, 14), bool)
    blocked[0] = blocked[-1] = True
    blocked[:, 0] = blocked[:, -1] = True
    grid = ibjps.GridMap(blocked, resolution=1.0)
    ob = MovingObstacle((7.8, 2.2), (7.8, 6.5), 1.0, 0.25)
    world = World(grid, np.array([grid.world_to_cell(6.5, 4.5)]), (ob,))
    nav = Navigator(grid)
    static_confirmed = real = 0
    for k in range(300):
        t = k * 0.05
        pose = (1.5 + 0.3 * t, 2.0, 0.3 * math.sin(3 * t))  # driven past, not by the navigator
        nav.step(pose, (0.3, 0.0), scan=world.scan(pose, t), t=t)
        static_confirmed += any(math.dist((q.x, q.y), ob.position(t)) > 1.0 and q.moving_count >= 3
                                for q in nav.tracker.tracks)
        tracks = nav._moving_obstacles()[0]
        assert all(math.dist((q.x, q.y), ob.position(t)) <= 1.0 for q in tracks), t
        real += any(math.dist((q.x, q.y), ob.position(t)) < 0.5 for q in tracks)
    assert static_confirmed > 50  # the jumping centroid is there to be fooled by
    assert real > 150  # and the real one is tracked (174 of 300 steps; it hides behind the cell at times)


def test_a_robot_stopped_at_its_safety_margin_beside_a_corner_drives_on():
    # Seed 9080 of the suite: the robot stopped 0.30 m (radius 0.25 + margin 0.05) above a wall's top face,
    # just right of its corner, the path going left round the corner and down. It aimed at a path point past
    # the corner along a line that keeps the radius but not the margin, could drive none of it, and aborted
    # after its recoveries; 0.27 m from the wall (inside the margin) no trajectory at all was allowed
    grid = ibjps.maps.bundled("complex30")
    for y in (14.27, 14.30):
        r = simulate(World(grid), (21.18, y, -2.9), (20.5, 10.5), max_time_s=30.0)
        assert r.outcome == "reached", (y, r.outcome, r.reason)
        assert r.min_clearance_m > 0.0


def test_a_robot_beside_the_lane_of_a_shuttle_gone_out_of_sight_waits_before_crossing(monkeypatch):
    # The robot has watched a shuttle along y = 5 until it went out of sight (round a corner, behind
    # something: in this world it is simply gone). It may be anywhere on its lane, so the robot waits
    # before crossing for two round trips of the lane; without that rule it crosses at once (seed 9021 of
    # the suite crossed so, and the obstacle came back into it).
    import ibjps.local.tracker as tracker_module
    from ibjps.sim.world import MovingObstacle
    from test_local_tracker import DT, faces

    grid = ibjps.GridMap(np.zeros((40, 40), dtype=bool), resolution=0.25)
    ob = MovingObstacle((3.0, 5.0), (7.0, 5.0), 1.5, 0.3)
    crossed, kept = {}, tracker_module.LOST_LANE_ROUNDS
    for rounds in (kept, 0.0):
        monkeypatch.setattr(tracker_module, "LOST_LANE_ROUNDS", rounds)
        nav = Navigator(grid)
        for k in range(int(round(10.0 / DT)) + 1):  # watched from t = -10 s to 0 s
            nav.tracker.update(faces(ob, k * DT), k * DT - 10.0)
        (tr,) = nav.tracker.moving_tracks()
        (lane,) = nav.tracker.lanes()
        window = rounds * 2.0 * math.hypot(lane[2] - lane[0], lane[3] - lane[1]) / tr.typical_speed
        r = simulate(World(grid), (5.0, 3.5, math.pi / 2), (5.0, 7.5), navigator=nav, max_time_s=40.0)
        assert r.outcome == "reached", (rounds, r.outcome, r.reason)
        in_lane = np.abs(r.y - 5.0) < lane[4] + 0.25
        crossed[rounds] = float(r.t[np.argmax(in_lane)])
        assert crossed[rounds] >= min(window, nav.tracker.memory_s) - 0.5, (rounds, crossed, window)
    assert crossed[0.0] < 1.5 < 4.0 < crossed[kept], crossed


def _corridor(x_lo: int, x_hi: int, height: int = 16) -> ibjps.GridMap:
    """1 m cells: a corridor from x = x_lo to x_hi (m) from y = 1 m to height - 1."""
    b = np.ones((height, x_hi + 2), bool)
    for y in range(1, height - 1):
        b[height - 1 - y, x_lo:x_hi] = False
    return ibjps.GridMap(b, resolution=1.0)


def _crossing_of(nav, y_line: float) -> float:
    """x where the navigator's path crosses the line y = y_line (the path runs up the corridor)."""
    xy = densify(nav.global_path_xy, 0.01)
    k = int(np.argmax(xy[:, 1] >= y_line))
    return float(xy[k, 0])


def _learnt_lane(grid, a, b, speed: float, pose, goal, gate: bool = True, trips: float = 5.0):
    """A navigator on ``grid`` at ``pose`` with ``goal`` that has watched a square shuttle between ``a`` and
    ``b`` (the laser below it) for ``trips`` round trips (five: both turning points are settled), and whether
    moving the crossing (``gate``) changed its path."""
    from ibjps.sim.world import MovingObstacle
    from test_local_tracker import DT, faces

    nav = Navigator(grid)
    assert nav.set_goal(goal, pose)
    ob = MovingObstacle(a, b, speed, 0.23)
    watch = trips * 2.0 * math.dist(a, b) / speed
    for k in range(int(watch / DT)):
        nav.tracker.update(faces(ob, k * DT), k * DT, origin=(pose[0], pose[1]))
    nav.t = watch
    assert len(nav.tracker.settled_lanes()) == (1 if trips >= 5.0 else 0)
    changed = nav._cross_lanes_at_gaps(pose) if gate else False
    return nav, changed


def test_a_path_across_a_lane_swept_wall_to_wall_crosses_it_beside_the_wall():
    # a 0.46 m square shuttles at 1 m/s across a 4 m passage, turning back 0.4 m from each wall. In the
    # middle the robot must get over the band its capsule sweeps (1.8 m, 1.7 s from rest) while the obstacle
    # is at either end: 1.6 s per round trip. Beside a wall it only comes while it turns at that end, and
    # the gap is about 5 s. The path must cross there, keeping the robot's clearance from the wall
    grid = _corridor(3, 7)
    pose, goal = (5.0, 4.0, math.pi / 2), (5.0, 13.5)
    nav, changed = _learnt_lane(grid, (3.4, 8.0), (6.6, 8.0), 1.0, pose, goal)
    assert changed
    x = _crossing_of(nav, 8.0)
    assert abs(x - 5.0) >= 1.5, x
    xy = densify(nav.global_path_xy, 0.02)
    assert LocalMap(grid).clearance(xy).min() >= nav.robot.outer_radius_m + nav.params.safety_margin
    assert np.allclose(xy[-1], goal)
    # the lane is where it was: asked again, the crossing stays
    assert not nav._cross_lanes_at_gaps(pose)


@pytest.mark.parametrize("trips, seen", [(1.6, (1, 2)), (2.3, (2, 2))])
def test_a_lane_is_crossed_at_its_gap_once_both_its_ends_are_confirmed_not_only_once_settled(trips, seen):
    # the wall-to-wall lane of the test above, watched for fewer round trips: its turning points are seen
    # ``seen`` times, none four times (settled). A lane settles only after its obstacle has turned at each
    # end four times: in suite run 5092 the robot stood 14 s at a door it could not cross before that. Seen
    # twice at each end (TURN_CONFIRM), the obstacle has shown where it turns, and the crossing moves; seen
    # once at an end, that end may be a centroid's jump, and it does not
    grid = _corridor(3, 7)
    pose, goal = (5.0, 4.0, math.pi / 2), (5.0, 13.5)
    nav, changed = _learnt_lane(grid, (3.4, 8.0), (6.6, 8.0), 1.0, pose, goal, trips=trips)
    (tr,) = nav.tracker.tracks + nav.tracker.lost
    assert sorted(q[2] for q in tr.turns) == list(seen)
    assert changed == (min(seen) >= TURN_CONFIRM)
    x = _crossing_of(nav, 8.0)
    assert (abs(x - 5.0) >= 1.5) == changed, x


def test_a_lane_no_crossing_of_which_leaves_time_enough_keeps_the_path():
    # seed 5092 of the suite: the same square at 0.55 m/s over 1.2 m of a 2 m passage. Even beside a wall
    # the gap (1.6 s) is shorter than the crossing from rest: moving the crossing would only make the robot
    # wait longer before it goes round the lane (seed 7009 timed out that way in a trial)
    grid = _corridor(4, 6)
    pose, goal = (5.0, 4.0, math.pi / 2), (5.0, 13.5)
    nav, changed = _learnt_lane(grid, (4.4, 8.0), (5.6, 8.0), 0.55, pose, goal)
    assert not changed


def test_a_lane_no_crossing_of_which_leaves_time_enough_is_gone_round_at_once_where_there_is_a_way():
    # the shut door of the test above (the square at 0.55 m/s over 1.2 m), across a 2 m corridor that has a
    # long way round: seed 9087 of the suite waited 10 s at such a lane before it went round, and timed out
    # 7 m from its goal. Once the lane is settled the robot plans round it, before any wait
    grid = _corridor_and_a_way_round()
    pose, goal = (9.5, 8.5, 0.0), (27.0, 8.5)
    nav, changed = _learnt_lane(grid, (12.0, 7.9), (12.0, 9.1), 0.55, pose, goal)
    assert changed
    xy = densify(nav.global_path_xy, 0.05)
    (ax, ay, bx, by, r, _speed), = nav.tracker.settled_lanes()
    assert min(_pt_seg(x, y, ax, ay, bx, by) for x, y in xy) >= r, "the new path keeps off the lane"
    assert np.allclose(xy[-1], goal)
    assert not nav._avoid_lanes  # only the shut lane was gone round; later plans are free to cross others
    # the lane is where it was: asked again on the new path, nothing changes
    assert not nav._cross_lanes_at_gaps(pose)


def test_two_shut_doors_are_both_gone_round_not_one_and_then_the_other():
    # two 2 m corridors side by side (y 7-9 and 11-13 m, x 8-18 m), each shut by the lane of the test above,
    # and a long way round along the map's edges. Round the first lane alone the plan goes through the other
    # corridor; round that one alone, back through the first: a new path every step (seed 9082 of the suite,
    # in a trial). The lanes found shut are kept, so the second plan goes round both, and stays
    from ibjps.sim.world import MovingObstacle
    from test_local_tracker import DT, faces

    b = np.zeros((40, 60), bool)  # 0.5 m cells, 30 x 20 m
    b[4:14, 16:36] = b[18:22, 16:36] = b[26:36, 16:36] = True
    grid = ibjps.GridMap(b, resolution=0.5)
    pose, goal = (7.0, 10.0, 0.0), (25.0, 10.0)
    obs = [MovingObstacle((9.5, y0 + 0.4), (9.5, y0 + 1.6), 0.55, 0.23) for y0 in (7.0, 11.0)]
    nav = Navigator(grid)
    assert nav.set_goal(goal, pose)
    assert float(nav.path.s[-1]) < 22.0  # straight through a corridor
    watch = 5 * 2.0 * 1.2 / 0.55
    for k in range(int(watch / DT)):
        nav.tracker.update(np.concatenate([faces(ob, k * DT) for ob in obs]), k * DT, origin=pose[:2])
    nav.t = watch
    lanes = nav.tracker.settled_lanes()
    assert len(lanes) == 2
    changes = [nav._cross_lanes_at_gaps(pose) for _ in range(4)]
    assert changes == [True, True, False, False], changes
    xy = densify(nav.global_path_xy, 0.05)
    for ax, ay, bx, by, r, _speed in lanes:
        assert min(_pt_seg(x, y, ax, ay, bx, by) for x, y in xy) >= r
    assert float(nav.path.s[-1]) > 30.0 and np.allclose(xy[-1], goal)  # the long way round


def test_a_path_across_a_short_lane_in_a_wide_hall_passes_beyond_its_end():
    # the same shuttle in a 6 m hall: beyond either end of its run the robot never meets it
    grid = _corridor(2, 8)
    pose, goal = (5.0, 4.0, math.pi / 2), (5.0, 13.5)
    nav, changed = _learnt_lane(grid, (4.4, 8.0), (5.6, 8.0), 0.55, pose, goal)
    assert changed
    radius = nav.tracker.settled_lanes()[0][4]
    x = _crossing_of(nav, 8.0)
    # the robot keeps its radius and margin from the obstacle's capsule, which turns at most 0.1 m beyond
    # where the obstacle does
    reach = radius + nav.robot.outer_radius_m + nav.params.safety_margin + 0.1
    assert x <= 4.4 - reach or x >= 5.6 + reach, (x, reach)


def test_a_path_across_a_long_lane_keeps_its_crossing():
    # a shuttle running 5 m across the hall leaves the middle free for seconds on end: no detour for that
    grid = _corridor(2, 8)
    pose, goal = (5.0, 4.0, math.pi / 2), (5.0, 13.5)
    before = None
    for gate in (False, True):
        nav, changed = _learnt_lane(grid, (2.5, 8.0), (7.5, 8.0), 0.55, pose, goal, gate)
        assert not changed
        x = _crossing_of(nav, 8.0)
        before = x if before is None else before
    assert x == before and abs(x - 5.0) < 0.3, (x, before)


def test_crossing_a_fast_lane_beside_the_wall_the_robot_gets_over_it_sooner(monkeypatch):
    # the 4 m passage of the test above, its shuttle at 1.3 m/s: 1.7 s of gap in the middle, against 2.2 s
    # needed, and about 4 s beside a wall. The robot has watched the lane for 30 s (it is settled); with the
    # crossing moved it gets over sooner at every phase of the obstacle (measured: 9.3 / 9.25 / 11.2 s
    # against 13.55 / 10.7 / 13.3 s), and keeps farther from the obstacle's centre (1.2-1.4 m against 1.0-1.3)
    from ibjps.sim.world import MovingObstacle
    from test_local_tracker import DT, faces

    grid = _corridor(3, 7, 18)
    pose, goal = (5.0, 5.0, math.pi / 2), (5.0, 15.5)
    arrival = {True: [], False: []}
    for gate in (True, False):
        if not gate:
            monkeypatch.setattr(Navigator, "_cross_lanes_at_gaps", lambda self, pose: False)
        for phase in (0.0, 2.6, 5.2):
            ob = MovingObstacle((3.4, 8.0), (6.6, 8.0), 1.3, 0.23, phase)
            nav = Navigator(grid)
            for k in range(-int(30.0 / DT), 0):
                nav.tracker.update(faces(ob, k * DT), k * DT, origin=pose[:2])
            assert len(nav.tracker.settled_lanes()) == 1
            r = simulate(World(grid, np.empty((0, 2), np.int64), (ob,)), pose, goal, max_time_s=40.0, navigator=nav)
            assert r.outcome == "reached", (gate, phase, r.outcome, r.reason)
            assert (r.replans >= 1) == gate  # the moved crossing is a new path
            arrival[gate].append(r.time_to_goal_s)
    gains = np.subtract(arrival[False], arrival[True])
    assert gains.min() > 0.0 and gains.sum() > 3.0, arrival


def test_a_robot_does_not_turn_on_the_spot_into_the_way_of_an_obstacle_coming_at_it(monkeypatch):
    # suite runs 9043 and 9099: a robot stopped facing away from its path turned on the spot towards it
    # while an obstacle came straight at it, and was run into. Here a square comes down at 1.2 m/s on the
    # line the robot stands on, facing away from its goal: turning on the spot (about 2 s), the robot is hit
    # (measured: at fault from 2.5 m, run into from 3 m); not turning while the obstacle would reach it,
    # the DWA takes it out of the way, and it reaches the goal 0.4 and 0.6 m clear of the obstacle
    from ibjps.sim.world import MovingObstacle

    blocked = np.ones((40, 48), bool)
    blocked[1:-1, 1:-1] = False
    grid = ibjps.GridMap(blocked, resolution=0.25)
    for rule in (True, False):
        if not rule:
            monkeypatch.setattr(Navigator, "_met_while_turning", lambda self, pose, err: False)
        for y0 in (7.5, 8.0):
            ob = MovingObstacle((4.0, y0), (4.0, 1.0), 1.2, 0.25)
            r = simulate(World(grid, np.empty((0, 2), np.int64), (ob,)), (4.0, 5.0, math.pi), (10.0, 5.0),
                         max_time_s=30.0)
            if rule:
                assert r.outcome == "reached" and r.min_clearance_m >= 0.3, (y0, r.outcome, r.min_clearance_m)
            else:
                assert r.outcome == "collision", (y0, r.outcome)


def test_a_robot_stuck_at_a_corner_is_not_kept_waiting_by_a_shuttle_passing_now_and_then(monkeypatch):
    # suite run 9094: from t = 89 s the robot stood at a wall's corner, where no trajectory forward kept its
    # margin. A shuttle passed by every 5.5 s; each time, for a step, the robot evaded (backing at 0.08 m/s),
    # and a robot evading counted as held up by the obstacle, so the 6 s watchdog restarted every 5.5 s and
    # never ran: it stood there until the time ran out (454 s). Now a robot that has not got 0.3 m away for
    # 2 s is held up only if it could drive with the moving obstacles left out; here it could not, so the
    # recoveries run and it reaches the goal (at 128.8 s, measured). Replayed from the start of the scenario
    # up to 135 s, with and without the rule
    from ibjps.sim.scenarios import random_scenario

    sc = random_scenario(9094, v_max=1.5)
    for check in (Navigator.HELD_CHECK_S, math.inf):
        monkeypatch.setattr(Navigator, "HELD_CHECK_S", check)
        r = simulate(sc.world(), sc.start_pose, sc.goal_xy, max_time_s=135.0)
        assert (r.outcome == "reached") == math.isfinite(check), (check, r.outcome, r.time_to_goal_s)


def test_a_way_closed_at_the_start_only_by_sensed_cells_is_planned_on_the_known_map():
    # seed 19053 of the suite gave up at 0 s: "no path on the map with 2 sensed obstacle cells" -- what the
    # laser saw in the one way to the goal (a moving obstacle, not yet known to move). The known map has a
    # way: the robot plans it, and the cells are dealt with on the way (here they are gone when it gets there)
    grid = _corridor(3, 5, 24)  # 2 m wide, y 1-23 m
    pose, goal = (4.0, 2.0, math.pi / 2), (4.0, 22.0)
    nav = Navigator(grid)
    nav.local_map.mark_points([(3.5, 14.5), (4.5, 14.5)])  # across the corridor, beyond the laser's 8 m
    assert nav.set_goal(goal, pose), nav.reason
    assert nav.state == "driving" and nav.path_blocked()
    r = simulate(World(grid), pose, goal, navigator=nav, max_time_s=60.0)
    assert r.outcome == "reached", (r.outcome, r.reason)
    # the known map closed: still a clear failure, with its reason
    closed = Navigator(_corridor(3, 5, 24))
    b = closed.grid.blocked.copy()
    b[9, :] = True
    closed = Navigator(ibjps.GridMap(b, resolution=1.0))
    closed.local_map.mark_points([(3.5, 4.5)])
    assert not closed.set_goal(goal, pose) and "unreachable" in closed.reason
