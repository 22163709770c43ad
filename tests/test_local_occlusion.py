"""The blind-corner speed limit: emergence points against a brute-force visibility, the limit against the
safety inequality it promises, and the DWA's window under the cap."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import ibjps
from ibjps.local import LocalMap
from ibjps.local.dwa import DWAPlanner
from ibjps.local.occlusion import blind_speed_limit, emergence_points
from ibjps.local.robot import FourWheelDiffDrive

LIMITS = dict(v_max=1.5, decel=1.5, obstacle_vel=1.5, reaction_time=0.2, clearance=0.6)


def crosses_square(ax, ay, bx, by, x, y):
    """The segment a-b runs through the inside of cell (x, y)'s square (Liang-Barsky clipping)."""
    t0, t1 = 0.0, 1.0
    for p, q in ((-(bx - ax), ax - (x - 0.5)), (bx - ax, (x + 0.5) - ax),
                 (-(by - ay), ay - (y - 0.5)), (by - ay, (y + 0.5) - ay)):
        if p == 0:
            if q <= 0:
                return False
            continue
        t = q / p
        if p < 0:
            t0 = max(t0, t)
        else:
            t1 = min(t1, t)
    return t1 - t0 > 1e-12


def brute_visible(blocked, gx, gy, x, y):
    """Cell (x, y)'s centre seen from (gx, gy): the segment crosses no blocked square (nor the map's outside)
    other than the robot's own cell -- every square tested, no grid traversal."""
    H, W = blocked.shape
    sx, sy = int(math.floor(gx + 0.5)), int(math.floor(gy + 0.5))
    for cy in range(-1, H + 1):
        for cx in range(-1, W + 1):
            if (cx, cy) == (sx, sy) or (0 <= cx < W and 0 <= cy < H and not blocked[cy, cx]):
                continue
            if crosses_square(gx, gy, x, y, cx, cy):
                return False
    return True


def brute_points(blocked, gx, gy, radius):
    H, W = blocked.shape
    state = {}
    for y in range(H):
        for x in range(W):
            if not blocked[y, x] and (x - gx) ** 2 + (y - gy) ** 2 <= radius ** 2:
                state[(x, y)] = brute_visible(blocked, gx, gy, x, y)
    pts = set()
    for (x, y), vis in state.items():
        if vis:
            continue
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if state.get((x + dx, y + dy)) is True:
                pts.add((x + 0.5 * dx, y + 0.5 * dy))
    return pts


grids = st.integers(0, 10_000).map(lambda s: np.random.default_rng(s).random((14, 16)) < 0.25)


@settings(max_examples=40, deadline=None)
@given(grids, st.floats(0.0, 15.0), st.floats(0.0, 13.0), st.floats(2.0, 8.0))
def test_emergence_points_are_the_edges_between_seen_and_hidden_free_cells(blocked, gx, gy, radius):
    # rays through a cell corner exactly are the only place the two constructions may differ (a grazed
    # corner): an offset no simple value cancels keeps the robot off the lines through two corners
    gx, gy = gx + 0.0123457, gy + 0.0076543
    blocked = blocked.copy()
    cx, cy = int(math.floor(gx + 0.5)), int(math.floor(gy + 0.5))
    blocked[min(cy, 13), min(cx, 15)] = False  # the robot stands on a free cell
    got = {(float(a), float(b)) for a, b in emergence_points(blocked, gx, gy, radius)}
    want = brute_points(blocked, gx, gy, radius)
    assert got == want


def corner_map():
    """A corridor (row 5) running west under a wall block; a side street (column 3) crosses it behind the
    block's west end, and a parallel corridor (row 1) lies behind the block, sealed from the robot's corridor
    except through the side street. Cells are 1 m."""
    b = np.zeros((8, 20), dtype=bool)
    b[2:5, 4:18] = True   # the block between the corridors
    b[6:, :] = True       # the corridor's south wall
    b[0, :] = True        # the north edge
    return ibjps.GridMap(b, resolution=1.0)


def world(lm, gx, gy):
    res, h = lm.tf[4], lm.tf[5]
    return (gx + 0.5) * res, (h - gy - 0.5) * res


def test_a_hidden_side_street_limits_the_speed_and_a_sealed_corridor_does_not():
    lm = LocalMap(corner_map())
    blocked = lm.blocked
    # far from the corner: nothing hidden is near enough to matter
    x, y = world(lm, 16.0, 5.0)
    far, pts = blind_speed_limit(blocked, lm.tf, (x, y, math.pi), **LIMITS)
    assert far == 1.5
    # the parallel corridor behind the block is hidden, but has no edge with a visible free cell near here
    g = lm.to_grid(pts) if len(pts) else np.empty((0, 2))
    assert not np.any((g[:, 1] < 2) & (g[:, 0] > 8)), g
    # nearing the corner (the street is column 3, the block ends at column 4) the limit falls, lowest a cell
    # before the street; in the crossing, where the robot sees up the street, it is lifted
    limits = []
    for gx in (7.0, 6.0, 5.0, 4.0, 3.0):
        x, y = world(lm, gx, 5.0)
        limits.append(blind_speed_limit(blocked, lm.tf, (x, y, math.pi), **LIMITS)[0])
    assert limits[0] == 1.5 and limits[1] > limits[2] > limits[3], limits
    assert limits[3] < 0.3 and limits[4] == 1.5, limits
    # the same place facing away from the corner: the street is behind the robot and does not count
    x, y = world(lm, 5.0, 5.0)
    assert blind_speed_limit(blocked, lm.tf, (x, y, 0.0), **LIMITS)[0] == 1.5
    # and no hidden obstacle limit at all when its speed is 0 (the parameter's "off")
    assert blind_speed_limit(blocked, lm.tf, (x, y, math.pi), **{**LIMITS, "obstacle_vel": 0.0})[0] == 1.5


def untouched_while_moving(points_robot_frame, v, p, samples=400):
    """The promise, restated: braking from v (after the reaction time), the robot cannot be touched while it
    moves by an obstacle that comes out of any point (not behind it) now."""
    if v <= 0:
        return True
    t_r, a = p["reaction_time"], p["decel"]
    for t in np.linspace(0.0, t_r + v / a, samples):
        tb = max(t - t_r, 0.0)
        d = v * min(t, t_r) + v * tb - 0.5 * a * tb * tb
        for ahead, left in points_robot_frame:
            if ahead >= -p["clearance"] and math.hypot(ahead - d, left) < p["clearance"] + p["obstacle_vel"] * t:
                return False
    return True


@settings(max_examples=60, deadline=None)
@given(grids, st.floats(0.5, 14.5), st.floats(0.5, 12.5), st.floats(-math.pi, math.pi))
def test_the_limit_is_the_largest_speed_that_keeps_its_promise(blocked, gx, gy, yaw):
    blocked = blocked.copy()
    blocked[int(math.floor(gy + 0.5)), int(math.floor(gx + 0.5))] = False
    lm = LocalMap(ibjps.GridMap(blocked, resolution=0.5, origin=(3.0, -1.0, 0.0)))
    g = np.array([[gx, gy]])
    res = 0.5
    x, y = 3.0 + (g[0, 0] + 0.5) * res, -1.0 + (14 - g[0, 1] - 0.5) * res
    limit, pts = blind_speed_limit(lm.blocked, lm.tf, (x, y, yaw), **LIMITS)
    rel = pts - [x, y]
    frame = np.stack([math.cos(yaw) * rel[:, 0] + math.sin(yaw) * rel[:, 1],
                      -math.sin(yaw) * rel[:, 0] + math.cos(yaw) * rel[:, 1]], axis=1)
    assert 0.0 <= limit <= 1.5
    # every speed up to the limit keeps the promise (the robot passes them all when it slows down) ...
    assert all(untouched_while_moving(frame, v, LIMITS) for v in np.linspace(0.0, limit, 12))
    # ... and the limit is not needlessly low: within 0.15 m/s above it some speed breaks the promise (the
    # kernel samples time coarsely and keeps the difference in hand, so it may stop a little short)
    if limit < 1.35:
        assert not all(untouched_while_moving(frame, v, LIMITS) for v in np.linspace(limit, limit + 0.15, 8))


def test_min_vel_is_a_floor_never_above_v_max():
    lm = LocalMap(corner_map())
    x, y = world(lm, 4.0, 5.0)
    raw, _ = blind_speed_limit(lm.blocked, lm.tf, (x, y, math.pi), **LIMITS)
    assert raw < 0.3
    assert blind_speed_limit(lm.blocked, lm.tf, (x, y, math.pi), **LIMITS, min_vel=0.3)[0] == 0.3
    assert blind_speed_limit(lm.blocked, lm.tf, (x, y, math.pi), **{**LIMITS, "v_max": 0.2}, min_vel=0.3)[0] == 0.2


@settings(max_examples=40, deadline=None)
@given(st.floats(0.0, 1.5), st.floats(-2.0, 2.0), st.floats(0.0, 1.5))
def test_the_dwa_samples_keep_under_the_cap_except_while_braking_to_it(v0, w0, cap):
    robot = FourWheelDiffDrive()
    dwa = DWAPlanner(robot)
    V, W, VT, WT, win = dwa._all_samples(v0, w0, v_cap=cap)
    floor = v0 - robot.acc_lim_x * dwa.params.control_period  # the hardest braking of one period
    assert np.all(V <= max(cap, floor) + 1e-9)
    assert win[1] <= max(cap, floor) + 1e-9
    # ramp samples accelerate towards targets: none beyond the cap
    assert np.all(dwa.ramp_samples(v0, w0, v_cap=cap)[2] <= cap + 1e-9)
    # the cap only ever removes speed: without it the window reaches at least as high
    assert dwa.window(v0, w0)[1] >= win[1] - 1e-12


def test_a_moving_obstacle_that_is_really_there_lifts_the_cap():
    # an obstacle coming up from behind at 1.5 m/s: every trajectory under a 0.3 m/s cap is caught; the
    # hypothetical obstacle of the cap matters less than this one, so the whole window is tried
    lm = LocalMap(ibjps.GridMap(np.zeros((20, 30), bool)))
    dwa = DWAPlanner()
    path = np.array([[5.0, 10.0], [28.0, 10.0]])
    pose, vel = (5.0, 10.0, 0.0), (1.2, 0.0)
    top = 1.2 - dwa.robot.acc_lim_x * dwa.params.control_period  # the capped window's upper edge
    capped = dwa.compute(lm, pose, vel, (8.0, 10.0), path, v_cap=0.3)
    assert capped.status == "ok" and capped.v <= top + 1e-9  # alone, the cap makes it brake
    chased = np.array([[3.9, 10.0, 1.5, 0.0, 0.3]])
    res = dwa.compute(lm, pose, vel, (8.0, 10.0), path, moving=chased, v_cap=0.3, check_all=True)
    assert res.status == "ok" and res.v > top + 1e-6, (res.status, res.v)
    # and every sample the cap allows was ruled out by the chase
    assert not np.any(res.valid[res.samples_v <= top + 1e-9])
