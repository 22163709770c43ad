"""The tracker of moving obstacles: turning points are learned, and the prediction covers where a shuttling
obstacle really goes -- including where it turns back, which constant velocity gets wrong."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ibjps.local.tracker import ObstacleTracker, _interval, _turn_range, enclosing_circle, predict
from ibjps.sim.world import MovingObstacle

SENSOR = (0.0, -6.0)  # where the faces are seen from
DT = 0.05  # scan period, s


def faces(ob: MovingObstacle, t: float, step: float = 0.05) -> np.ndarray:
    """Points on the faces of the obstacle's square that face the sensor (what a laser would return)."""
    cx, cy = ob.position(t)
    h = ob.half_size_m
    u = np.arange(-h, h + 1e-9, step)
    pts = []
    if SENSOR[1] < cy - h:
        pts.append(np.stack([cx + u, np.full_like(u, cy - h)], 1))
    if SENSOR[1] > cy + h:
        pts.append(np.stack([cx + u, np.full_like(u, cy + h)], 1))
    if SENSOR[0] < cx - h:
        pts.append(np.stack([np.full_like(u, cx - h), cy + u], 1))
    if SENSOR[0] > cx + h:
        pts.append(np.stack([np.full_like(u, cx + h), cy + u], 1))
    return np.concatenate(pts)


def watch(ob: MovingObstacle, until: float) -> ObstacleTracker:
    tracker = ObstacleTracker()
    for k in range(int(round(until / DT)) + 1):
        tracker.update(faces(ob, k * DT), k * DT, origin=SENSOR)
    return tracker


def segment_distance(p, a, b) -> float:
    p, a, b = (np.asarray(v, float) for v in (p, a, b))
    e = b - a
    u = 0.0 if not e.any() else min(1.0, max(0.0, float(np.dot(p - a, e) / np.dot(e, e))))
    return float(np.hypot(*(p - a - u * e)))


def test_the_interval_along_the_line():
    inf = math.inf
    assert _interval(1.0, inf, inf) == (-1.0, 1.0)  # may turn back at any moment
    assert _interval(1.0, inf, 0.4) == (-0.4, 1.0)  # ... but not beyond a known turning point behind
    assert _interval(0.5, 2.0, inf) == (0.5, 0.5)  # heading for a known turning point
    assert _interval(3.0, 2.0, inf) == (1.0, 2.0)  # turned there, and may turn again on the way back
    assert _interval(3.0, 2.0, 1.0) == (1.0, 1.0)  # shuttling between two known points
    assert _interval(5.5, 2.0, 1.0) == pytest.approx((-0.5, -0.5))  # 2 ahead, 3 back to -1, 0.5 forward again
    assert _interval(1.0, 0.0, 0.0) == (0.0, 0.0)  # both points where it is (a degenerate line)
    lo, hi = _turn_range(0.5, 1.0, 0.1, 0.1)  # a short line: it stays between its two turning points
    assert -0.1 - 1e-12 <= lo <= hi <= 0.1 + 1e-12


def test_turning_points_are_learned_at_both_ends():
    ob = MovingObstacle((-2.0, 0.0), (2.0, 0.0), 1.0, 0.3)
    tracker = watch(ob, 13.0)  # more than a cycle (8 s)
    (tr,) = tracker.tracks
    xs = sorted(q[0] for q in tr.turns)
    assert len(xs) == 2
    assert xs[0] == pytest.approx(-2.0, abs=0.25) and xs[1] == pytest.approx(2.0, abs=0.25)
    assert abs(tr.axis[0]) == pytest.approx(1.0, abs=0.02)


def test_a_velocity_mostly_across_the_known_line_is_not_put_on_it():
    from ibjps.local.tracker import Track

    tr = Track(0.0, 0.0, 0.0, 0.0, 0.5, 0.0, history=[(0.0, 0.0, 0.0, 0.6, 0.2)], axis=(1.0, 0.0), line_known=True)
    tr.fit_vx, tr.fit_vy = 0.6, 0.1  # along the line, a little jitter aside: the jitter is dropped
    assert tr.line_velocity == pytest.approx((0.6, 0.0))
    tr.fit_vx, tr.fit_vy = -0.2, 0.6  # mostly across: the line is wrong (seed 7052), the fit stands
    assert tr.line_velocity == pytest.approx((-0.2, 0.6))
    cap = predict([tr], [1.0], 0.0)[0, 0]  # and the capsule runs the way the obstacle does
    assert cap[3] == pytest.approx(0.6, abs=1e-9) and cap[5] == pytest.approx(math.hypot(0.2, 0.6))


def test_before_a_turning_point_is_known_the_prediction_reaches_back():
    ob = MovingObstacle((-3.0, 0.0), (3.0, 0.0), 1.0, 0.3)
    tr = watch(ob, 2.0).tracks[0]  # moving +x, no turn seen yet
    assert not tr.turns
    cap = predict([tr], [1.0], 0.0)[0, 0]
    assert cap[0] == pytest.approx(tr.x - 1.0 * cap[5], abs=1e-9) and cap[2] == pytest.approx(tr.x + cap[5], abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(st.floats(1.5, 4.0), st.floats(0.3, 1.5), st.floats(0.2, 0.35), st.floats(0.0, 1.0),
       st.floats(0.0, math.pi), st.sampled_from([1.3, 4.3]))
def test_the_prediction_covers_a_shuttling_obstacle(length, speed, half, when, angle, cycles):
    a = (-0.5 * length * math.cos(angle), -0.5 * length * math.sin(angle))
    b = (-a[0], -a[1])
    ob = MovingObstacle(a, b, speed, half)
    cycle = 2 * length / speed
    # both ends seen (1.3 cycles), or seen often enough to be settled (4.3), then anywhere in a cycle
    t0 = cycles * cycle + when * cycle
    tracker = watch(ob, t0)
    (tr,) = tracker.tracks
    times = np.arange(1, 41) * DT  # the DWA's 2 s horizon
    cap = predict([tr], times, 0.15)[0]
    for k, t in enumerate(times):
        # the tracker sees the lit faces only: every point it will see of them then lies in the capsule (a
        # prediction from the centroids of the faces missed points by up to 0.2 m in a quarter of such cases)
        d = max(segment_distance(p, cap[k, :2], cap[k, 2:4]) for p in faces(ob, t0 + t))
        assert d <= cap[k, 4], (t, d, cap[k])


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=1, max_size=40),
       st.floats(0.0, 1.0))
def test_the_enclosing_circle_holds_every_point_and_is_the_smallest(points, collinear):
    from scipy.optimize import minimize

    xy = np.array(points, dtype=float)
    if collinear > 0.5:  # the faces of one side of a square lie on a line: the degenerate case
        xy[:, 1] = 0.3 * xy[:, 0] + 1.0
    x, y, r = enclosing_circle(xy)
    assert np.hypot(xy[:, 0] - x, xy[:, 1] - y).max() <= r + 1e-9
    # an independent check of smallness: the farthest point from any centre is at least r away, searched by
    # a general minimiser from the centroid and from the circle's own centre nudged aside
    def reach(c):
        return float(np.hypot(xy[:, 0] - c[0], xy[:, 1] - c[1]).max())

    for start in (xy.mean(axis=0), np.array([x + 0.1, y - 0.1])):
        best = minimize(reach, start, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-10}).fun
        assert best >= r - 1e-6


def test_a_square_is_tracked_at_its_centre_on_two_faces_and_then_on_one():
    # seen from below and to the left, the lit faces form an L; their centroid lies 0.21 m from the square's
    # centre towards the sensor, and a circle round the centroid that holds the faces would have a radius of
    # 0.47 m, against 0.42 m round the square's centre
    h = 0.3
    ob = MovingObstacle((2.0, 0.0), (0.0, 0.0), 1.0, h)  # from x = 2 to straight ahead of the sensor
    lit = faces(ob, 0.0)
    assert len(np.unique(lit[:, 0])) > 2 and len(np.unique(lit[:, 1])) > 2  # both faces lit
    tracker = ObstacleTracker(margin_m=0.2)
    (tr,) = tracker.update(lit, 0.0, origin=SENSOR)
    assert (tr.x, tr.y) == pytest.approx((2.0, 0.0), abs=1e-9)
    assert tr.radius == pytest.approx(h * math.sqrt(2) + 0.2, abs=1e-9)
    cx, cy = lit.mean(axis=0)
    assert np.hypot(lit[:, 0] - cx, lit[:, 1] - cy).max() > 0.47
    # at x = 0 only the bottom face is lit: the smallest circle round it sits on the face, h nearer the sensor,
    # but the track knows the body's size and puts it behind the face, at its centre
    for k in range(1, 41):
        tracker.update(faces(ob, k * DT), k * DT, origin=SENSOR)
    lit = faces(ob, 2.0)
    assert np.allclose(lit[:, 1], -h) and enclosing_circle(lit)[1] == pytest.approx(-h)
    (tr,) = tracker.tracks
    assert (tr.x, tr.y) == pytest.approx((0.0, 0.0), abs=1e-6)
    assert tr.radius == pytest.approx(h * math.sqrt(2) + 0.2, abs=1e-9)
    # without the sensor's position it stays on the face
    blind = ObstacleTracker(margin_m=0.2)
    for k in range(41):
        blind.update(faces(ob, k * DT), k * DT)
    assert blind.tracks[0].y == pytest.approx(-h, abs=1e-6)


def test_constant_velocity_misses_the_turn_that_the_prediction_covers():
    # a check that the coverage test above can fail: just before the obstacle turns at B, straight-line
    # extrapolation puts it past B, far from where it really is
    ob = MovingObstacle((-2.0, 0.0), (2.0, 0.0), 1.2, 0.3)
    t0 = 2 * 4.0 / 1.2 + 3.3 / 1.2  # second pass, 0.7 m before B
    tr = watch(ob, t0).tracks[0]
    t = 1.5
    truth = faces(ob, t0 + t).mean(axis=0)
    cv = np.array([tr.x + tr.vx * t, tr.y + tr.vy * t])
    assert np.hypot(*(cv - truth)) > 1.0
    cap = predict([tr], [t], 0.15)[0, 0]
    assert segment_distance(truth, cap[:2], cap[2:4]) <= cap[4]


def test_a_track_lost_and_seen_again_on_its_line_keeps_what_it_learnt():
    ob = MovingObstacle((-2.0, 0.0), (2.0, 0.0), 1.0, 0.3)
    tracker = watch(ob, 13.0)
    t = 13.0
    for _ in range(20):  # hidden for a second
        t += DT
        tracker.update(np.empty((0, 2)), t)
    assert not tracker.tracks and len(tracker.lost) == 1
    t += DT
    (tr,) = tracker.update(faces(ob, t), t)
    assert len(tr.turns) == 2 and tr.line_known
    ((ax, ay, bx, by, r),) = tracker.lanes()
    assert sorted([ax, bx]) == pytest.approx([-2.3, 2.3], abs=0.3) and abs(ay) < 0.5 and abs(by) < 0.5
    tracker.reset()
    assert not tracker.lanes()


def _lost_after_one_turn():
    """A shuttle on a long lane (-4 <-> 4 m, 1 m/s) watched until it has turned once, at B = 4 m, and run
    back to 2.5 m; then hidden for 2 s (behind something): it is 0.5 m from A's side of where it was lost."""
    ob = MovingObstacle((-4.0, 0.0), (4.0, 0.0), 1.0, 0.3)
    tracker = watch(ob, 9.5)
    assert len(tracker.tracks[0].turns) == 1
    t = 9.5
    for _ in range(40):
        t += DT
        tracker.update(np.empty((0, 2)), t)
    assert not tracker.tracks and len(tracker.lost) == 1
    return ob, tracker, t + DT


def test_a_shuttle_lost_with_one_turning_point_is_recognised_where_it_could_have_got_to():
    # seen again 2 m farther on, 3.5 m from its one turning point: the same obstacle, which keeps its line
    # and that turning point (before, a track with one turning point was revived only within 1 m of it, and
    # a shuttle hidden again and again behind an obstacle never had its lane learnt: seed 15006)
    ob, tracker, t = _lost_after_one_turn()
    (tr,) = tracker.update(faces(ob, t), t)
    assert tr.line_known and len(tr.turns) == 1 and tr.turns[0][0] == pytest.approx(4.0, abs=0.4)
    assert not tracker.lost


@pytest.mark.parametrize("x", [-3.9, 5.5])
def test_a_new_obstacle_where_the_lost_one_could_not_be_is_a_new_track(x):
    # on the same line, but 6.4 m away after 2 s at 1 m/s (-3.9), or past the point it turns at (5.5)
    _, tracker, t = _lost_after_one_turn()
    u = np.arange(-0.3, 0.31, 0.05)
    (tr,) = tracker.update(np.stack([x + u, np.full_like(u, -0.3)], 1), t)
    assert not tr.turns and not tr.line_known
    assert len(tracker.lost) == 1


@pytest.mark.parametrize("ahead, revived", [(0.8, True), (-0.8, True), (3.0, False), (-3.0, False)])
def test_a_shuttle_lost_before_any_turn_is_recognised_only_where_it_could_have_got_to(ahead, revived):
    # watched for 3 s of a 12 m lane (its line known, no turning point yet), hidden for 0.5 s: at 1 m/s it
    # is within 0.5 m (and a metre's slack) of where it was lost. Before, with no turning point to bound
    # it, anything within a metre of the unbounded line took over that line (seed 7052: 55 degrees off)
    ob = MovingObstacle((-6.0, 0.0), (6.0, 0.0), 1.0, 0.3)
    tracker = watch(ob, 3.0)
    (tr,) = tracker.tracks
    assert tr.line_known and not tr.turns
    x_lost, t = tr.x, 3.0
    for _ in range(10):
        t += DT
        tracker.update(np.empty((0, 2)), t)
    assert not tracker.tracks and len(tracker.lost) == 1
    u = np.arange(-0.3, 0.31, 0.05)
    t += DT
    (tr,) = tracker.update(np.stack([x_lost + ahead + u, np.full_like(u, -0.3)], 1), t)
    assert tr.line_known == revived
    assert len(tracker.lost) == (0 if revived else 1)


def test_a_turning_point_bounds_the_prediction_once_seen_twice_and_tighter_once_settled():
    # shuttling -2 <-> 2 m at 1 m/s (8 s a cycle); at 1 m from B heading for it, 2 s and 1.5 s ahead
    ob = MovingObstacle((-2.0, 0.0), (2.0, 0.0), 1.0, 0.3)
    for t0, seen_at_b in ((11.0, 1), (19.0, 2), (35.0, 4)):
        tr = watch(ob, t0).tracks[0]
        b = [q for q in tr.turns if q[0] > 1.0]
        assert len(b) == 1 and b[0][2] == seen_at_b
        cap = predict([tr], [2.0, 1.5], 0.0)[0]
        far = np.maximum(cap[:, 0], cap[:, 2])
        if seen_at_b == 1:  # once may be a centroid jump: it may run on past B
            assert far[0] >= tr.x + 2.0 * cap[0, 5] * 0.999
        elif seen_at_b == 2:  # twice: it turns at B, give or take TURN_MARGIN_M (and it may be slower)
            assert far.max() <= b[0][0] + 0.3 + 1e-9 and far[1] > b[0][0] + 0.25
        else:  # settled: it turns within TURN_SETTLED_MARGIN_M of B, at nearly its speed
            assert far.max() <= b[0][0] + 0.1 + 1e-9


def test_between_two_settled_turning_points_the_capsule_does_not_grow_aside():
    # shuttling -2 <-> 2 m at 1 m/s (8 s a cycle): at 19 s each end has been seen twice, at 35 s four times
    # (settled). Only before that may it turn aside: the radius grows with the time ahead (moving_uncertainty)
    ob = MovingObstacle((-2.0, 0.0), (2.0, 0.0), 1.0, 0.3)
    times = np.arange(1, 41) * DT
    for t0, settled in ((19.0, False), (35.0, True)):
        tr = watch(ob, t0).tracks[0]
        assert sorted(q[2] for q in tr.turns) == ([4, 4] if settled else [2, 2])
        cap = predict([tr], times, 0.15)[0]
        grown = cap[:, 4] - tr.radius
        if settled:
            assert np.allclose(grown, 0.0)
        else:
            assert np.allclose(grown, 0.15 * cap[:, 5] * times) and grown[-1] > 0.25


def test_a_turning_point_the_obstacle_runs_past_is_forgotten():
    # the centroid jumps back 0.6 m for a few scans (a partial view), which looks like a turn; the obstacle
    # then runs on past that point, so it was no turning point
    ob = MovingObstacle((-3.0, 0.0), (3.0, 0.0), 1.0, 0.3)
    tracker = ObstacleTracker()
    fake = []
    for k in range(int(4.0 / DT)):
        t = k * DT
        pts = faces(ob, t)
        if 2.0 <= t < 2.3:
            pts = pts - [0.6, 0.0]
        tracker.update(pts, t)
        (tr,) = tracker.tracks
        if 2.0 <= t < 2.6 and tr.turns:
            fake = fake or [q for q in tr.turns if q[0] > -1.5]
    assert fake, "the jump was not taken for a turn: the test shows nothing"
    (tr,) = tracker.tracks
    assert tr.x > fake[0][0] + 0.5
    assert not [q for q in tr.turns if abs(q[0] - fake[0][0]) < 0.2]


def test_only_tracks_seen_where_free_space_was_are_moving_and_have_lanes():
    ob = MovingObstacle((-2.0, 0.0), (2.0, 0.0), 1.0, 0.3)
    runs = {}
    for evidence in (None, True, False):
        tracker = ObstacleTracker()
        for k in range(int(round(13.0 / DT)) + 1):
            pts = faces(ob, k * DT)
            tracker.update(pts, k * DT, dynamic=None if evidence is None else np.full(len(pts), evidence))
        runs[evidence] = tracker
    # without flags every point counts as evidence: the same as flagging them all
    assert len(runs[None].lanes()) == len(runs[True].lanes()) == 1
    assert len(runs[True].moving_tracks(dynamic_s=5.0)) == 1
    # the same motion with no point ever where free space was (a static obstacle whose lit faces change
    # fakes this motion): confirmed moving by its centroid alone, but no moving track and no lane
    (tr,) = runs[False].tracks
    assert tr.moving_count >= runs[False].confirm and tr.dynamic_t == -math.inf
    assert runs[False].moving_tracks(dynamic_s=5.0) == [] and runs[False].lanes() == []
    # the evidence is kept for dynamic_s seconds after the last flagged point
    tracker = ObstacleTracker()
    for k in range(int(round(4.0 / DT)) + 1):
        t = k * DT
        pts = faces(ob, t)
        tracker.update(pts, t, dynamic=np.full(len(pts), t <= 1.0))
    assert tracker.moving_tracks(dynamic_s=3.5) and not tracker.moving_tracks(dynamic_s=2.5)
    with pytest.raises(ValueError, match="flags"):
        tracker.update(np.zeros((3, 2)), 5.0, dynamic=[True])


def test_a_moving_track_survives_a_scan_in_which_its_hits_split_in_two():
    # A corner hides the middle of an obstacle for one scan: its hits fall in two groups more than link_m
    # apart, and the leading one starts a young track. In the next scan the whole face is seen again, its
    # centroid nearer that young track than the established one. The established track must keep the
    # obstacle: handing it to the young track (not yet known to move) drops the moving obstacle, and its
    # cells would count as a new static obstacle on the path (seed 5022 of the suite re-planned so)
    def face(cx, lo=-0.45, hi=0.45):
        x = np.arange(cx + lo, cx + hi + 1e-9, 0.03)
        return np.stack([x, np.full_like(x, -0.45)], 1)

    tracker = ObstacleTracker()
    t = 0.0
    for k in range(41):  # 2 s at 1 m/s along +x
        t = k * DT
        tracker.update(face(t), t)
    (tr,) = tracker.moving_tracks()
    watched = len(tr.history)
    t += DT
    split = np.concatenate([face(t, -0.45, -0.3), face(t, 0.3, 0.45)])
    assert len(tracker.update(split, t)) == 2
    for _ in range(3):
        t += DT
        tracker.update(face(t), t)
        (tr,) = tracker.moving_tracks()
        assert len(tr.history) > watched and tr.x == pytest.approx(t, abs=0.05)


def test_a_moving_obstacle_passing_a_static_one_is_not_merged_with_it():
    # An unknown static obstacle (its hits never where free space was seen) 0.36 m beside a shuttle's lane:
    # nearer than link_m, so one cluster would hold both, and its centroid would follow neither (seed 11016
    # of the suite: the robot evaded that merged track and drove into the real obstacle). Flagged hits keep
    # them apart; without flags (every hit counts as dynamic) they merge, which shows what the test tests.
    ob = MovingObstacle((-3.0, 0.0), (3.0, 0.0), 1.0, 0.24)
    u = np.arange(-0.5, 0.5 + 1e-9, 0.05)
    wall = np.stack([u, np.full_like(u, 0.6)], 1)  # the lit face of a 1 m square centred at (0, 1.1)
    worst = {}
    for flagged in (True, False):
        tracker = ObstacleTracker()
        worst[flagged] = 0.0
        for k in range(int(round(6.0 / DT)) + 1):
            t = k * DT
            moving = faces(ob, t)
            pts = np.concatenate([moving, wall])
            dyn = np.r_[np.ones(len(moving), bool), np.zeros(len(wall), bool)] if flagged else None
            tracker.update(pts, t, dynamic=dyn)
            if t < 1.0:
                continue
            true = ob.position(t)
            err = min(math.dist((tr.x, tr.y), true) for tr in tracker.tracks)
            worst[flagged] = max(worst[flagged], err)
            if flagged:
                (tr,) = tracker.moving_tracks(dynamic_s=5.0)
                assert math.dist((tr.x, tr.y), true) < 0.3
                assert any(abs(s.x) < 0.05 and abs(s.y - 0.6) < 0.05 for s in tracker.tracks)
    assert worst[True] < 0.3 < worst[False]


def test_a_shuttle_lost_from_sight_is_kept_on_its_lane_and_is_moving_when_seen_again():
    ob = MovingObstacle((-1.0, 0.0), (1.0, 0.0), 1.5, 0.3)
    tracker = watch(ob, 10.0)
    (lane,) = tracker.lanes()
    (seen,) = tracker.moving_tracks()
    assert 1.0 < seen.typical_speed < 1.6
    assert not len(tracker.lost_lanes(10.0)), "a track in sight is predicted from its motion, not its lane"
    t_lost = 10.0
    t, kept = t_lost, None
    while t < t_lost + 20.0:  # hidden (behind a corner): scans with nothing on it
        t += DT
        tracker.update(np.empty((0, 2)), t)
        hidden = tracker.lost_lanes(t)
        if t - t_lost > tracker.max_age_s + DT and len(hidden):
            (row,) = hidden
            assert row[:5] == pytest.approx(lane, abs=1e-9) and row[5] == seen.typical_speed
            kept = t
    assert kept is not None, "the lost track's lane was never given"
    length = math.hypot(lane[2] - lane[0], lane[3] - lane[1])
    # kept for two round trips of the lane at the obstacle's speed, counted from when it was last seen
    assert kept - t_lost == pytest.approx(2 * 2 * length / seen.typical_speed, abs=2 * DT)
    # seen again on its lane (within memory_s) it counts as moving from its first scan, at its speed
    tracker = watch(ob, 10.0)
    for k in range(1, 41):
        tracker.update(np.empty((0, 2)), 10.0 + k * DT)
    t = 12.0 + DT
    tracker.update(faces(ob, t), t)
    (tr,) = tracker.moving_tracks()
    assert tr.moving_count == 0 and tr.typical_speed == seen.typical_speed
    assert not len(tracker.lost_lanes(t)), "the obstacle is in sight again: its lane is no longer the guess"


def test_a_lane_is_settled_once_the_obstacle_has_turned_at_both_ends_four_times():
    # settled_lanes feeds the navigator's choice of where to cross a lane: only lanes whose rhythm is known
    ob = MovingObstacle((-1.0, 0.0), (1.0, 0.0), 1.0, 0.3)  # a round trip every 4 s
    early, late = watch(ob, 8.0), watch(ob, 20.0)
    assert len(early.lanes()) == 1 and early.settled_lanes() == []
    (lane,) = late.settled_lanes()
    ax, ay, bx, by, radius, speed = lane
    assert (ax, ay, bx, by, radius) == late.lanes()[0]
    assert sorted([ax, bx])[0] < -1.0 < 1.0 < sorted([ax, bx])[1] and abs(ay) < 0.1 and abs(by) < 0.1
    assert speed == pytest.approx(1.0, abs=0.15)


def test_a_lanes_round_trip_is_its_length_there_and_back_and_none_for_an_obstacle_not_moving_now():
    # the robot waits a round trip at a shuttle (Navigator._round_trips_near); a lane whose obstacle's typical
    # speed is down to a jitter's (no more than min_speed) has no round trip to wait for, not one of minutes
    ob = MovingObstacle((-1.0, 0.0), (1.0, 0.0), 1.0, 0.3)
    tracker = watch(ob, 20.0)
    ((ax, ay, bx, by, _r, trip),) = tracker.lane_round_trips()
    (tr,) = tracker.tracks
    assert trip == pytest.approx(2.0 * math.hypot(bx - ax, by - ay) / tr.typical_speed)
    assert 4.0 < trip < 7.0  # 2 x (2 m + the turning margins) at about 1 m/s
    tr.typical_speed = 0.9 * tracker.min_speed
    ((*_, trip),) = tracker.lane_round_trips()
    assert trip == math.inf
