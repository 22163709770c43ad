"""The DWA: the window respects the limits, a colliding trajectory is never chosen, Eq. (8) as documented."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ibjps
from ibjps.local import DWAParams, DWAPlanner, FourWheelDiffDrive, LocalMap
from test_local_costmap import brute_clearance

DWA = DWAPlanner()


@settings(max_examples=200, deadline=None)
@given(st.floats(-0.2, 1.5), st.floats(-2.0, 2.0))
def test_the_window_is_what_the_accelerations_reach_in_one_period(v0, w0):
    r, T = DWA.robot, DWA.params.control_period
    V, W, (v_lo, v_hi, w_lo, w_hi) = DWA.samples(v0, w0)
    assert len(V) >= 1000  # (the wheel limit never cuts a default window)
    assert np.all(np.abs(V - v0) <= r.acc_lim_x * T + 1e-9)
    assert np.all(np.abs(W - w0) <= r.acc_lim_theta * T + 1e-9)
    assert np.all(r.feasible(V, W))
    assert v_lo >= min(r.min_vel_x, v0) - 1e-12 and v_hi <= r.max_vel_x + 1e-12
    if w_lo <= 0 <= w_hi:
        assert 0.0 in W  # driving straight is always a choice


def test_default_step_samples_at_least_1000_trajectories():
    V, W, _ = DWA.samples(0.5, 0.0)
    assert len(V) >= 1000


def _twist_at(planner, v, w, vt, wt, t):
    """The twist of a sample's trajectory at time t: the command during the first roll-out step, then moving
    towards the target at the acceleration limits, one roll-out step at a time."""
    p, r = planner.params, planner.robot
    dt = p.sim_time / p.sim_steps
    k = min(int(t / dt + 1e-9), p.sim_steps - 1)
    return (v + float(np.clip(vt - v, -r.acc_lim_x * dt * k, r.acc_lim_x * dt * k)),
            w + float(np.clip(wt - w, -r.acc_lim_theta * dt * k, r.acc_lim_theta * dt * k)))


def _braking_twist(planner, v, w, t):
    """The twist at time t of braking from (v, w) to a stop on the same arc: both scaled by one factor that
    falls, one roll-out step at a time, as fast as the slower of the two acceleration limits allows."""
    p, r = planner.params, planner.robot
    dt = p.sim_time / p.sim_steps
    n = max(abs(v) / (r.acc_lim_x * dt), abs(w) / (r.acc_lim_theta * dt))
    f = 0.0 if n == 0 else max(0.0, 1.0 - int(t / dt + 1e-9) / n)
    return v * f, w * f


def _poses(planner, pose, v, w, vt=None, wt=None, n=600, brake=False):
    """n + 1 poses along a sample's trajectory (constant twist without a target; ``brake``: braking from
    the command on its arc), integrated finely."""
    vt = v if vt is None else vt
    wt = w if wt is None else wt
    dt = planner.params.sim_time / n
    out = [tuple(pose)]
    for j in range(n):
        t = (j + 0.5) * dt
        twist = _braking_twist(planner, v, w, t) if brake else _twist_at(planner, v, w, vt, wt, t)
        out.append(FourWheelDiffDrive.integrate(out[-1], *twist, dt))
    return out


def _rollout_clear(blocked, pose, v, w, planner, n=600, vt=None, wt=None, brake=False):
    """Brute force: the robot's circles along the trajectory at n points keep their radius from every square."""
    H = blocked.shape[0]
    worst = math.inf
    for x, y, th in _poses(planner, pose, v, w, vt, wt, n, brake):
        for ox, oy, rad in planner.circles:
            px, py = x + math.cos(th) * ox - math.sin(th) * oy, y + math.sin(th) * ox + math.cos(th) * oy
            worst = min(worst, brute_clearance(blocked, px - 0.5, H - py - 0.5) - rad)
    return worst


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 100_000), st.sampled_from([None, (0.5, 0.3)]))
def test_a_trajectory_through_an_obstacle_is_never_chosen(seed, footprint):
    rng = np.random.default_rng(seed)
    blocked = rng.random((14, 14)) < 0.25
    grid = ibjps.GridMap(blocked)
    lm = LocalMap(grid)
    planner = DWAPlanner(FourWheelDiffDrive(footprint_m=footprint))
    # a start pose that is itself clear, safety margin included (inside the margin, the margin shrinks to
    # the gap the robot has: see the next test)
    for _ in range(100):
        x, y = rng.uniform(0.5, 13.5, 2)
        th = rng.uniform(-math.pi, math.pi)
        if _rollout_clear(blocked, (x, y, th), 0.0, 0.0, planner, n=1) > 1e-6:
            break
    else:
        return
    v0, w0 = rng.uniform(0, 1.5), rng.uniform(-2, 2)
    goal = rng.uniform(0.5, 13.5, 2)
    res = planner.compute(lm, (x, y, th), (v0, w0), goal, np.array([[x, y], goal]), check_all=True)
    if res.status == "ok":
        i = res.chosen
        assert (res.samples_v[i], res.samples_w[i]) == (res.v, res.w)
        # the trajectory it was chosen for is clear, and so is braking to a stop on its command's arc
        assert _rollout_clear(blocked, (x, y, th), res.v, res.w, planner,
                              vt=res.samples_vt[i], wt=res.samples_wt[i]) >= -1e-9
        assert _rollout_clear(blocked, (x, y, th), res.v, res.w, planner, brake=True) >= -1e-9
        assert res.valid[np.argmin(res.cost)] and np.argmin(res.cost) == i
    else:
        assert res.status == "no_trajectory" and not res.valid.any()
        assert abs(res.v) <= abs(v0) and abs(res.w) <= abs(w0)          # braking
        assert res.v * w0 == pytest.approx(res.w * v0, abs=1e-9)         # on the same arc
    # the exact test of every sample agrees with brute force on a few of them
    ramps = np.flatnonzero((res.samples_vt != res.samples_v) | (res.samples_wt != res.samples_w))
    assert len(ramps) > 0
    for i in np.concatenate([rng.choice(len(res.valid), 5, replace=False), rng.choice(ramps, 3)]):
        # a ramp sample is kept when its trajectory and braking on its command's arc are both clear
        clear = min(_rollout_clear(blocked, (x, y, th), res.samples_v[i], res.samples_w[i], planner, n=300,
                                   vt=res.samples_vt[i], wt=res.samples_wt[i]),
                    _rollout_clear(blocked, (x, y, th), res.samples_v[i], res.samples_w[i], planner, n=300,
                                   brake=True))
        if res.valid[i]:
            assert clear >= -1e-9
        elif clear > 0.02:  # discarded: the exact test saw a collision brute force confirms (or a near miss)
            pytest.fail(f"sample {i} discarded with clearance {clear}")


def test_lazy_and_full_checking_choose_the_same_command():
    rng = np.random.default_rng(3)
    blocked = rng.random((14, 14)) < 0.2
    blocked[6:9, 6:9] = False
    lm = LocalMap(ibjps.GridMap(blocked))
    a = DWA.compute(lm, (7.0, 7.0, 0.3), (0.8, 0.1), (12.0, 9.0), np.array([[7.0, 7.0], [12.0, 9.0]]))
    b = DWA.compute(lm, (7.0, 7.0, 0.3), (0.8, 0.1), (12.0, 9.0), np.array([[7.0, 7.0], [12.0, 9.0]]),
                    check_all=True)
    assert (a.v, a.w, a.status) == (b.v, b.w, b.status)


def test_open_space_prefers_driving_at_the_goal():
    lm = LocalMap(ibjps.GridMap(np.zeros((30, 30), bool)))
    res = DWA.compute(lm, (5.0, 15.0, 0.0), (1.0, 0.0), (25.0, 15.0), np.array([[5.0, 15.0], [25.0, 15.0]]))
    assert res.status == "ok" and res.w == 0.0 and res.v == pytest.approx(min(1.5, 1.0 + 1.5 * 0.05))


def test_zero_velocity_and_coincident_goal_give_no_nan():
    lm = LocalMap(ibjps.GridMap(np.zeros((10, 10), bool)))
    res = DWA.compute(lm, (5.0, 5.0, 0.0), (0.0, 0.0), (5.0, 5.0), np.array([[5.0, 5.0]]))
    assert np.all(np.isfinite(res.cost[res.valid])) and math.isfinite(res.v) and math.isfinite(res.w)
    res = DWA.compute(lm, (5.0, 5.0, 0.0), (float("nan"), 0.0), (6.0, 5.0), np.empty((0, 2)))
    assert math.isfinite(res.v)
    with pytest.raises(ValueError, match="finite"):
        DWA.compute(lm, (float("nan"), 5.0, 0.0), (0.0, 0.0), (6.0, 5.0), np.empty((0, 2)))


def test_moving_obstacle_predicted_into_the_way_is_avoided():
    lm = LocalMap(ibjps.GridMap(np.zeros((20, 20), bool)))
    path = np.array([[2.0, 10.0], [18.0, 10.0]])
    free = DWA.compute(lm, (2.0, 10.0, 0.0), (1.5, 0.0), (18.0, 10.0), path)
    # an obstacle crossing the robot's line 2 m ahead, arriving there in about a second
    moving = np.array([[4.2, 8.5, 0.0, 1.5, 0.3]])
    res = DWA.compute(lm, (2.0, 10.0, 0.0), (1.5, 0.0), (18.0, 10.0), path, moving=moving)
    assert res.v < free.v or res.w != free.w
    t = np.linspace(0, DWA.params.sim_time, 201)
    traj = np.array(_poses(DWA, (2.0, 10.0, 0.0), res.v, res.w, res.samples_vt[res.chosen],
                           res.samples_wt[res.chosen], n=200))
    ob = moving[0, :2] + moving[0, 2:4] * t[:, None]
    assert np.all(np.hypot(*(traj[:, :2] - ob).T) >= 0.3 + DWA.circles[0, 2] - 1e-9) or res.status == "evade"


def test_sim_time_shorter_than_the_braking_time_is_refused():
    with pytest.raises(ValueError, match="braking time"):
        DWAPlanner(FourWheelDiffDrive(max_vel_x=2.0, acc_lim_x=0.5), DWAParams(sim_time=2.0))


def test_eq8_weights_change_the_choice_as_documented():
    # with only the Path term the robot steers back onto the path; with only Goal it drives straight on
    lm = LocalMap(ibjps.GridMap(np.zeros((30, 30), bool)))
    path = np.array([[5.0, 12.0], [25.0, 12.0]])
    only_path = DWAPlanner(params=DWAParams(heading_weight=0, goal_weight=0, path_weight=1, occdist_weight=0))
    r = only_path.compute(lm, (5.0, 15.0, 0.0), (1.0, 0.0), (25.0, 15.0), path)
    assert r.w < 0  # turn right, towards y = 12


def test_a_predicted_capsule_is_kept_clear_of_at_every_step():
    # the obstacle may be anywhere on a segment across the robot's line (it might turn back): no chosen
    # trajectory may come within the capsule's radius of the segment at the same step
    lm = LocalMap(ibjps.GridMap(np.zeros((20, 20), bool)))
    path = np.array([[2.0, 10.0], [18.0, 10.0]])
    steps = DWA.params.sim_steps
    cap = np.zeros((1, steps, 6))
    cap[0, :, :4] = [3.9, 8.0, 3.9, 12.0]
    cap[0, :, 4] = np.linspace(0.3, 0.5, steps)
    cap[0, :, 5] = 1.0
    res = DWA.compute(lm, (2.0, 10.0, 0.0), (0.5, 0.0), (18.0, 10.0), path, moving=cap, check_all=True)
    assert res.status == "ok" and 0 < res.n_valid < len(res.valid)
    for k in np.flatnonzero(res.valid):
        poses = _poses(DWA, (2.0, 10.0, 0.0), res.samples_v[k], res.samples_w[k], res.samples_vt[k],
                       res.samples_wt[k], n=steps * 20)
        for step in range(steps):
            pose = poses[(step + 1) * 20]
            u = min(1.0, max(0.0, (pose[1] - 8.0) / 4.0))
            gap = math.hypot(pose[0] - 3.9, pose[1] - 8.0 - 4.0 * u) - cap[0, step, 4] - DWA.circles[0, 2]
            assert gap >= -1e-9
    with pytest.raises(ValueError, match="predicted moving obstacles"):
        DWA.compute(lm, (2.0, 10.0, 0.0), (1.0, 0.0), (18.0, 10.0), path, moving=np.zeros((1, steps + 1, 6)))


@settings(max_examples=100, deadline=None)
@given(st.floats(-0.2, 1.5), st.floats(-2.0, 2.0))
def test_ramp_samples_start_in_the_window_and_accelerate_within_the_limits(v0, w0):
    r, p = DWA.robot, DWA.params
    V, W, VT, WT = DWA.ramp_samples(v0, w0)
    v_lo, v_hi, w_lo, w_hi = DWA.window(v0, w0)
    assert len(V) > 0
    assert np.all((V >= v_lo - 1e-12) & (V <= v_hi + 1e-12) & (W >= w_lo - 1e-12) & (W <= w_hi + 1e-12))
    # every ramp goes somewhere the window does not reach, from the window's edge towards it
    assert np.all((np.abs(VT - v0) > r.acc_lim_x * p.control_period) |
                  (np.abs(WT - w0) > r.acc_lim_theta * p.control_period))
    dt = p.sim_time / p.sim_steps
    for i in range(0, len(V), 7):
        twists = np.array([_twist_at(DWA, V[i], W[i], VT[i], WT[i], (k + 0.5) * dt) for k in range(p.sim_steps)])
        assert np.all(np.abs(np.diff(twists[:, 0])) <= r.acc_lim_x * dt + 1e-9)
        assert np.all(np.abs(np.diff(twists[:, 1])) <= r.acc_lim_theta * dt + 1e-9)
        assert np.all(r.feasible(twists[:, 0], twists[:, 1]))
        assert np.allclose(DWA.rollout((0.0, 0.0, 0.0), V[i], W[i], VT[i], WT[i])[-1],
                           _poses(DWA, (0.0, 0.0, 0.0), V[i], W[i], VT[i], WT[i], n=p.sim_steps)[-1])
    # without ramp samples the DWA is the classic one: its samples are the window's
    plain = DWAPlanner(params=DWAParams(ramp_vx_samples=0))
    assert len(plain.ramp_samples(v0, w0)[0]) == 0
    lm = LocalMap(ibjps.GridMap(np.zeros((10, 10), bool)))
    res = plain.compute(lm, (5.0, 5.0, 0.0), (v0, w0), (8.0, 5.0), np.array([[5.0, 5.0], [8.0, 5.0]]))
    assert np.array_equal(res.samples_v, DWA.samples(v0, w0)[0])
    assert np.array_equal(res.samples_vt, res.samples_v) and np.array_equal(res.samples_wt, res.samples_w)


def test_from_a_standstill_a_ramp_crosses_a_lane_before_the_obstacle_returns():
    # a lane 1 m ahead, free for the next 1.8 s and then taken: a constant-twist trajectory from rest crawls
    # and never gets across; accelerating through is the way
    lm = LocalMap(ibjps.GridMap(np.zeros((20, 20), bool)))
    path = np.array([[2.0, 10.0], [18.0, 10.0]])
    steps = DWA.params.sim_steps
    t = DWA.times()
    cap = np.zeros((1, steps, 6))
    cap[0, :, :4] = [3.0, 6.0, 3.0, 14.0]
    cap[0, :, 4] = np.where(t >= 1.8, 0.3, -100.0)  # (a negative radius: nothing there yet)
    cap[0, :, 5] = 1.0
    res = DWA.compute(lm, (2.0, 10.0, 0.0), (0.0, 0.0), (18.0, 10.0), path, moving=cap, check_all=True)
    i = res.chosen
    assert res.status == "ok" and res.v > 0 and res.samples_vt[i] > res.v  # it starts and keeps accelerating
    poses = _poses(DWA, (2.0, 10.0, 0.0), res.v, res.w, res.samples_vt[i], res.samples_wt[i], n=steps)
    k = int(np.searchsorted(t, 1.8 - 1e-9))
    assert all(p[0] > 3.0 + 0.3 + DWA.circles[0, 2] for p in poses[k + 1:])  # across in time
    window = ~((res.samples_vt != res.samples_v) | (res.samples_wt != res.samples_w))
    crossing = [k for k in np.flatnonzero(window & res.valid)
                if _poses(DWA, (2.0, 10.0, 0.0), res.samples_v[k], res.samples_w[k], n=steps)[-1][0] > 3.0]
    assert not crossing  # no constant-twist trajectory gets across


def test_in_a_dead_end_a_ramp_that_brakes_to_a_stop_is_a_valid_trajectory():
    # a 1 m corridor ending 0.7 m ahead of the robot, which comes in at 0.6 m/s: every constant twist of the
    # window runs into the end within the horizon, and slowing down to a stop is still a plan the robot can
    # drive (before, a ramp also had to pass the test at its constant command, so no braking ramp did)
    blocked = np.ones((20, 20), bool)
    blocked[9, 1:6] = False  # row 9 is y in [10, 11): free from x = 1 to x = 6
    lm = LocalMap(ibjps.GridMap(blocked))
    pose = (5.0, 10.5, 0.0)
    path = np.array([[5.0, 10.5], [5.6, 10.5]])
    res = DWA.compute(lm, pose, (0.6, 0.0), (5.6, 10.5), path, check_all=True)
    ramp = (res.samples_vt != res.samples_v) | (res.samples_wt != res.samples_w)
    assert not (res.valid & ~ramp).any()  # no window sample
    assert res.status == "ok" and ramp[res.chosen]
    i = res.chosen
    assert res.samples_vt[i] < res.v < 0.6  # slowing down
    assert _rollout_clear(blocked, pose, res.v, res.w, DWA, vt=res.samples_vt[i], wt=res.samples_wt[i]) >= 0
    assert _rollout_clear(blocked, pose, res.v, res.w, DWA, brake=True) >= 0
    # its constant command would not have passed
    assert _rollout_clear(blocked, pose, res.v, res.w, DWA) < 0


@pytest.mark.parametrize("v0, x_line, y0, speed", [(0.9, 3.2, 11.5, 1.2), (0.6, 2.9, 11.0, 1.2), (1.2, 3.2, 11.0, 1.2),
                                                    (0.9, 2.9, 11.0, 0.8), (1.2, 2.9, 11.0, 0.8),
                                                    (1.5, 3.2, 11.0, 1.2)])
def test_evading_an_obstacle_that_cannot_be_avoided_brakes_and_does_not_close_in(v0, x_line, y0, speed):
    # an obstacle coming down from the robot's left across its way, too close to stop short of or cross
    # ahead of (its predicted radius grows): every trajectory meets it, and the robot must not drive towards
    # it -- braking, and turning away from it, not towards it (measured before the closing-in term: it
    # accelerated in the first case and turned left in the second; before the term for the speed towards
    # it at the meeting, it accelerated in the fourth, kept its speed in the fifth and turned left in the
    # last)
    lm = LocalMap(ibjps.GridMap(np.zeros((20, 20), bool)))
    path = np.array([[2.0, 10.0], [18.0, 10.0]])
    t = DWA.times()
    cap = np.zeros((1, len(t), 6))
    cap[0, :, 0] = cap[0, :, 2] = x_line
    cap[0, :, 1] = cap[0, :, 3] = y0 - speed * t
    cap[0, :, 4] = 0.5 + 0.2 * t
    cap[0, :, 5] = speed
    res = DWA.compute(lm, (2.0, 10.0, 0.0), (v0, 0.0), (18.0, 10.0), path, moving=cap)
    assert res.status == "evade"
    assert res.v < v0 and res.w <= 0.0


@settings(max_examples=60, deadline=None)
@given(st.floats(0.001, 0.049), st.floats(-math.pi, math.pi), st.floats(0.0, 1.0))
def test_a_robot_inside_its_safety_margin_moves_without_closing_in(gap, th, v0):
    # a wall along y = 2 (the bottom rows blocked), the robot's centre radius + gap above it: closer than its
    # safety margin. With the full margin every trajectory, turning on the spot included, was discarded and
    # the robot stood there for good; now one is chosen, and it comes no nearer than the gap less
    # MARGIN_SLACK_M, and never nearer than the radius
    from ibjps.local.dwa import MARGIN_SLACK_M

    blocked = np.zeros((12, 12), bool)
    blocked[-2:, :] = True  # rows 10, 11 = world y in [0, 2)
    lm = LocalMap(ibjps.GridMap(blocked))
    r = DWA.robot.robot_radius
    pose = (6.0, 2.0 + r + gap, th)
    circles = DWA.circles_at(*lm.arrays(), lm.tf, pose)
    assert circles[0, 2] == pytest.approx(r + max(0.0, gap - MARGIN_SLACK_M), abs=1e-9)
    if math.sin(th) < 0:
        v0 = 0.0  # (driving at the wall it could not brake in time: stopped, it can always turn away)
    res = DWA.compute(lm, pose, (v0, 0.0), (6.0, 8.0), np.array([pose[:2], (6.0, 8.0)]))
    assert res.status == "ok"
    i = res.chosen
    worst = min(p[1] for p in _poses(DWA, pose, res.v, res.w, res.samples_vt[i], res.samples_wt[i])) - 2.0 - r
    assert worst >= max(0.0, gap - MARGIN_SLACK_M) - 1e-6
    # outside the margin nothing changes
    assert DWA.circles_at(*lm.arrays(), lm.tf, (6.0, 2.0 + r + 0.06, th)) is DWA.circles


# --- the compiled evaluate against a straightforward reference ---------------------------------------------

SMALL = DWAPlanner(params=DWAParams(vx_samples=7, vth_samples=9, ramp_vx_samples=3, ramp_vth_samples=5,
                                    sim_steps=12))


def _reference_evaluate(planner, lm, pose, V, W, VT, WT, goal, path, moving, evade, circles):
    """Eq. (8) and the moving-obstacle rules of :func:`~ibjps.local.dwa.evaluate`, top to bottom in plain
    Python: every trajectory rolled out, every circle tested against every obstacle at every step (no
    culling), then the exact static test in order of cost (every sample). Returns (cost, gap, valid)."""
    from ibjps.local.costmap import world_to_grid
    from ibjps.local.dwa import EVADE_EARLY, EVADE_TOWARDS, _bilinear, brake_free, profile_free

    p, r = planner.params, planner.robot
    blocked, dist = lm.arrays()
    tf, res = lm.tf, lm.tf[4]
    steps, dt = p.sim_steps, p.sim_time / p.sim_steps
    dv, dw = r.acc_lim_x * dt, r.acc_lim_theta * dt
    H, Wd = blocked.shape
    path_s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
    n = len(V)
    cost, gap, valid = np.full(n, np.inf), np.zeros(n), np.zeros(n, bool)
    for i in range(n):
        x, y, th = pose
        ok, best, hit_t, meet = True, p.occ_range, math.inf, 0.0
        dyn_gap = gap_first = gap_early = 1e9
        for k in range(steps):
            v = float(np.clip(VT[i], V[i] - dv * k, V[i] + dv * k))
            w = float(np.clip(WT[i], W[i] - dw * k, W[i] + dw * k))
            if abs(w) < 1e-9:
                x, y = x + v * dt * math.cos(th), y + v * dt * math.sin(th)
            else:
                th1 = th + w * dt
                x, y, th = x + v / w * (math.sin(th1) - math.sin(th)), y - v / w * (math.cos(th1) - math.cos(th)), th1
            for ox, oy, rad in circles:
                px, py = x + math.cos(th) * ox - math.sin(th) * oy, y + math.sin(th) * ox + math.cos(th) * oy
                for ax, ay, bx, by, orad, speed in moving[:, k]:
                    ex, ey = bx - ax, by - ay
                    L2 = ex * ex + ey * ey
                    u = min(1.0, max(0.0, ((px - ax) * ex + (py - ay) * ey) / L2)) if L2 > 0 else 0.0
                    g = math.hypot(px - ax - u * ex, py - ay - u * ey) - (
                        orad + rad + 0.5 * (abs(v) + abs(w) * math.hypot(ox, oy) + speed) * dt)
                    dyn_gap = min(dyn_gap, g)
                    gap_first = min(gap_first, g) if k == 0 else gap_first
                    gap_early = min(gap_early, g) if k == EVADE_EARLY else gap_early
                    if g < 0 and hit_t == math.inf:
                        hit_t = k
                        dx, dy = ax + u * ex - px, ay + u * ey - py
                        dn = math.hypot(dx, dy)
                        meet = abs(v) if dn < 1e-9 else max(0.0, v * (math.cos(th) * dx + math.sin(th) * dy) / dn)
                        ok = ok and evade
                gx, gy = world_to_grid(px, py, tf)
                cx, cy = int(math.floor(gx + 0.5)), int(math.floor(gy + 0.5))
                if not (0 <= cx < Wd and 0 <= cy < H) or blocked[cy, cx]:
                    ok = False
                best = min(best, max(0.0, (_bilinear(dist, gx, gy) - 0.5) * res - rad))
        if not ok:
            continue
        a = math.atan2(goal[1] - y, goal[0] - x) - th
        near = math.hypot(goal[0] - x, goal[1] - y) <= 1e-6
        heading = 0.0 if near else abs(math.atan2(math.sin(a), math.cos(a))) / math.pi
        d_path, remaining = math.hypot(goal[0] - x, goal[1] - y), math.hypot(goal[0] - x, goal[1] - y)
        for j in range(len(path) - 1):
            (ax, ay), (bx, by) = path[j], path[j + 1]
            L2 = (bx - ax) ** 2 + (by - ay) ** 2
            u = min(1.0, max(0.0, ((x - ax) * (bx - ax) + (y - ay) * (by - ay)) / L2)) if L2 > 0 else 0.0
            d = math.hypot(x - ax - u * (bx - ax), y - ay - u * (by - ay))
            if d < d_path:
                d_path, remaining = d, d + path_s[-1] - (path_s[j] + u * (path_s[j + 1] - path_s[j]))
        wt = planner.weights
        cost[i] = wt[0] * (wt[1] * heading + wt[2] * remaining / planner.reach + wt[3] * d_path / planner.reach
                           + wt[4] * (p.occ_range - best) / p.occ_range)
        if evade:
            closing = max(0.0, gap_first - gap_early) if steps > EVADE_EARLY else 0.0
            ttc = min((hit_t + 1) * dt, steps * dt)  # the first meeting's time (the horizon without one)
            cost[i] -= 1e3 * (dyn_gap + wt[5] * ttc - 0.3 * max(V[i], 0.0) - closing - EVADE_TOWARDS * meet)
        args = (circles, blocked, dist, tf)
        free = profile_free(*pose, V[i], W[i], VT[i], WT[i], dv, dw, dt, steps, *args)
        if free and (VT[i] != V[i] or WT[i] != W[i]):
            free = brake_free(*pose, V[i], W[i], dv, dw, dt, steps, *args)
        valid[i], gap[i] = free, best if free else 0.0
        cost[i] = cost[i] if free else np.inf
    return cost, gap, valid


def _random_scene(seed, planner):
    """A cluttered 16 x 16 map, a clear start, a twist and 8 moving obstacles: Kalman-like discs moving at
    0.3-1.5 m/s (a = b, radius growing with time), capsules (a != b), and two that exist only at the last
    step, one where a sample's trajectory ends and one just past the farthest reach of the fastest."""
    rng = np.random.default_rng(seed)
    blocked = rng.random((16, 16)) < 0.15
    lm = LocalMap(ibjps.GridMap(blocked))
    for _ in range(200):
        x, y = rng.uniform(2.0, 14.0, 2)
        th = float(rng.uniform(-math.pi, math.pi))
        if _rollout_clear(blocked, (x, y, th), 0.0, 0.0, planner, n=1) > 1e-6:
            break
    pose = (float(x), float(y), th)
    twist = (float(rng.uniform(0.0, 1.5)), float(rng.uniform(-1.5, 1.5)))
    V, W, VT, WT, _ = planner._all_samples(*twist)
    t = planner.times()
    steps = len(t)
    moving = np.zeros((8, steps, 6))
    for q in range(5):
        a = rng.uniform(-math.pi, math.pi)
        d, speed, head = rng.uniform(0.8, 3.5), rng.uniform(0.3, 1.5), rng.uniform(-math.pi, math.pi)
        ox, oy = x + d * math.cos(a), y + d * math.sin(a)
        moving[q, :, 0] = moving[q, :, 2] = ox + speed * math.cos(head) * t
        moving[q, :, 1] = moving[q, :, 3] = oy + speed * math.sin(head) * t
        moving[q, :, 4] = rng.uniform(0.2, 0.4) + np.sqrt(0.05**2 + (0.1 * speed * t) ** 2 + 0.02 * t**3 / 3)
        moving[q, :, 5] = speed
    ax, ay = x + rng.uniform(-3, 3), y + rng.uniform(-3, 3)
    moving[5, :, :4] = [ax, ay, ax + rng.uniform(-2, 2), ay + rng.uniform(-2, 2)]
    moving[5, :, 4] = 0.2 + 0.1 * t
    moving[5, :, 5] = 1.0
    # only at the last step: at the end of a random sample's roll-out, and just past the fastest one's end
    moving[6:, :, 4] = -100.0
    k = int(rng.integers(len(V)))
    end = planner.rollout(pose, V[k], W[k], VT[k], WT[k])[-1]
    moving[6, -1] = [end[0], end[1], end[0], end[1], 0.05, 0.5]
    f = int(np.argmax(np.maximum(np.abs(V), np.abs(VT))))
    vmax = max(abs(V[f]), abs(VT[f]))
    reach = vmax * planner.params.sim_time + 0.4
    far = (x + math.cos(th) * reach, y + math.sin(th) * reach)
    moving[7, -1] = [far[0], far[1], far[0], far[1], 0.4 - 1e-4 - planner.circles[0, 2], 0.0]
    goal = rng.uniform(1.0, 15.0, 2)
    return lm, pose, twist, (V, W, VT, WT), goal, np.array([pose[:2], goal]), moving


def _kernel(planner, lm, pose, samples, goal, path, moving, evade, check_all=True):
    from ibjps.local.dwa import evaluate

    p, r = planner.params, planner.robot
    V, W, VT, WT = samples
    blocked, dist = lm.arrays()
    circles = planner.circles_at(blocked, dist, lm.tf, pose)
    path_s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
    dt = p.sim_time / p.sim_steps
    n = len(V)
    cost, gap, valid = np.empty(n), np.empty(n), np.empty(n, dtype=np.bool_)
    i = evaluate(*pose, V, W, VT, WT, r.acc_lim_x * dt, r.acc_lim_theta * dt, dt, p.sim_steps, circles, blocked,
                 dist, lm.tf, goal[0], goal[1], path, path_s, planner.weights, planner.reach, p.occ_range,
                 np.ascontiguousarray(moving), evade, check_all, cost, gap, valid)
    return i, cost, gap, valid, circles


@pytest.mark.parametrize("evade", [False, True])
def test_the_culled_kernel_matches_a_straightforward_reference_on_random_scenes(evade):
    # same validity flags, costs and choice as the reference that tests every obstacle at every step; on
    # these scenes the obstacles cull, meet mid-way and meet only at the last step
    met_last = 0
    for seed in range(30):
        lm, pose, twist, samples, goal, path, moving = _random_scene(seed, SMALL)
        i, cost, gap, valid, circles = _kernel(SMALL, lm, pose, samples, goal, path, moving, evade)
        rc, rg, rv = _reference_evaluate(SMALL, lm, pose, *samples, goal, path, moving, evade, circles)
        assert np.array_equal(valid, rv), seed
        assert np.allclose(cost[valid], rc[valid], rtol=0, atol=1e-9) and np.allclose(gap, rg, rtol=0, atol=1e-12)
        if rv.any():
            j = int(np.argmin(rc))
            assert i >= 0 and (i == j or abs(cost[i] - rc[j]) <= 1e-9), seed  # (or a floating-point tie)
        else:
            assert i == -1
        # the last-step obstacles: without them, some sample that met them is kept
        if not evade:
            _, _, _, without, _ = _kernel(SMALL, lm, pose, samples, goal, path, moving[:6], evade)
            met_last += int(np.count_nonzero(without & ~valid))
    if not evade:
        assert met_last > 0  # the scenes do exercise a meeting at the last step


def test_an_obstacle_met_only_at_the_last_step_rules_out_exactly_those_trajectories():
    # the classic window (no ramps, so the reach bound is tight): a still obstacle just touching, at the
    # last step only, the fastest straight trajectory's end -- as far as any trajectory gets; 0.2 mm further
    # out it touches nothing
    plain = DWAPlanner(params=DWAParams(ramp_vx_samples=0))
    lm = LocalMap(ibjps.GridMap(np.zeros((20, 20), bool)))
    pose, path = (4.0, 10.0, 0.0), np.array([[4.0, 10.0], [16.0, 10.0]])
    V, W, VT, WT, _ = plain._all_samples(1.0, 0.0)
    steps, dt = plain.params.sim_steps, plain.params.sim_time / plain.params.sim_steps
    f = int(np.argmax(np.where(W == 0, V, -1)))
    end = plain.rollout(pose, V[f], W[f])[-1]
    touch = 0.1 + plain.circles[0, 2] + 0.5 * V[f] * dt  # obstacle radius + circle + half the relative step
    for extra, meets in ((-1e-4, True), (1e-4, False)):
        moving = np.zeros((1, steps, 6))
        moving[0, :, 4] = -100.0
        ox = end[0] + touch + extra
        moving[0, -1] = [ox, end[1], ox, end[1], 0.1, 0.0]
        i, cost, gap, valid, circles = _kernel(plain, lm, pose, (V, W, VT, WT), (16.0, 10.0), path, moving, False)
        assert valid[f] != meets
        rc, rg, rv = _reference_evaluate(plain, lm, pose, V, W, VT, WT, (16.0, 10.0), path, moving, False, circles)
        assert np.array_equal(valid, rv) and i == int(np.argmin(rc))


def test_evading_chooses_what_the_reference_chooses():
    # an obstacle coming straight at the robot: compute() falls back to evading; its choice is the
    # reference's best on the same (backing-off) samples
    lm = LocalMap(ibjps.GridMap(np.zeros((20, 20), bool)))
    path = np.array([[2.0, 10.0], [18.0, 10.0]])
    t = SMALL.times()
    cap = np.zeros((2, len(t), 6))
    cap[0, :, 0] = cap[0, :, 2] = 3.2
    cap[0, :, 1] = cap[0, :, 3] = 11.0 - 1.2 * t
    cap[0, :, 4], cap[0, :, 5] = 0.5 + 0.2 * t, 1.2
    cap[1, :, 0] = cap[1, :, 2] = 9.0 - 0.5 * t  # far off, only culled
    cap[1, :, 1] = cap[1, :, 3] = 14.0
    cap[1, :, 4], cap[1, :, 5] = 0.3, 0.5
    res = SMALL.compute(lm, (2.0, 10.0, 0.0), (0.9, 0.0), (18.0, 10.0), path, moving=cap)
    assert res.status == "evade"
    samples = (res.samples_v, res.samples_w, res.samples_vt, res.samples_wt)
    rc, _, rv = _reference_evaluate(SMALL, lm, (2.0, 10.0, 0.0), *samples, (18.0, 10.0), path, cap, True,
                                    SMALL.circles)
    assert rv[res.chosen] and res.cost[res.chosen] == pytest.approx(rc[rv].min(), abs=1e-9)
