"""Wait or go round (path-velocity decomposition) and the progress watchdog, through their interfaces."""

import math

import numpy as np

import ibjps
from ibjps.local.recovery import RECOVERIES, ProgressWatchdog
from ibjps.local.waiting import go_round, swept_cells, wait_time

DT = 0.05
TIMES = np.arange(1, 201) * DT  # 10 s


def _cv(x, y, vx, vy, r, times=TIMES):
    """One obstacle at constant velocity in the DWA's (K, S, 6) format."""
    out = np.empty((1, len(times), 6))
    out[0, :, 0] = out[0, :, 2] = x + vx * times
    out[0, :, 1] = out[0, :, 3] = y + vy * times
    out[0, :, 4] = r
    out[0, :, 5] = math.hypot(vx, vy)
    return out


def _meets(path, pred, t0, keep, speed):
    """Brute force: does the robot starting at t0 meet the obstacle anywhere on the path?"""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
    for p, sj in zip(path, s, strict=True):
        tj = t0 + sj / speed
        k = int(round(tj / DT)) - 1
        if k < 0 or k >= pred.shape[1]:
            continue
        if math.hypot(p[0] - pred[0, k, 0], p[1] - pred[0, k, 1]) < pred[0, k, 4] + keep:
            return True
    return False


PATH = np.stack([np.linspace(0.0, 3.0, 61), np.zeros(61)], axis=1)


def test_a_crossing_obstacle_makes_the_robot_wait_just_long_enough():
    pred = _cv(1.5, -1.2, 0.0, 0.6, 0.3)  # it comes up across the path at x = 1.5 m
    w = wait_time(PATH, pred, TIMES, keep_m=0.3, speed=1.5)
    assert _meets(PATH, pred, 0.0, 0.3, 1.5)  # setting off at once would meet it
    assert 0.0 < w < math.inf
    assert not _meets(PATH, pred, w, 0.3, 1.5)
    # and no earlier start on the grid would do
    assert all(_meets(PATH, pred, t0, 0.3, 1.5) for t0 in np.concatenate([[0.0], TIMES[TIMES < w - 1e-9]]))


def test_an_obstacle_standing_on_the_path_never_lets_the_robot_by_and_one_going_away_does_at_once():
    assert wait_time(PATH, _cv(2.0, 0.0, 0.0, 0.0, 0.3), TIMES, 0.3, 1.5) == math.inf
    assert wait_time(PATH, _cv(-1.0, 0.0, -1.0, 0.0, 0.3), TIMES, 0.3, 1.5) == 0.0
    assert wait_time(PATH, np.zeros((0, len(TIMES), 6)), TIMES, 0.3, 1.5) == 0.0


def test_going_round_only_when_it_is_quicker_than_waiting():
    assert go_round(math.inf, 5.0, 30.0, 1.5)
    assert not go_round(2.0, 5.0, 30.0, 1.5)  # 20 s round against 2 + 3.3 s
    assert go_round(20.0, 5.0, 30.0, 1.5)
    assert not go_round(math.inf, 5.0, None, 1.5)


def test_the_swept_cells_cover_every_predicted_disc():
    grid = ibjps.GridMap(np.zeros((40, 60), bool), resolution=0.1)
    pred = _cv(1.0, 2.0, 1.0, 0.0, 0.25, times=np.arange(1, 21) * 0.1)  # from x 1.1 to 3.0 m at y 2 m
    mask = swept_cells(grid, pred)
    for x in np.linspace(1.1, 3.0, 12):
        c = grid.world_to_cell(x, 2.0)
        assert mask[c[1], c[0]]
    assert not mask[grid.world_to_cell(0.5, 2.0)[::-1]] and not mask[grid.world_to_cell(2.0, 2.5)[::-1]]


def test_the_watchdog_counts_standing_still_but_not_waiting():
    wd = ProgressWatchdog(oscillation_timeout=2.0, oscillation_distance=0.3, controller_patience=1.0,
                          max_recoveries=2)
    wd.new_goal(0.0)
    whys = [wd.observe(k * 0.1, (0.0, 0.0), 10.0, True) for k in range(25)]
    assert whys[19] is None and whys[-1] is not None and "no progress" in whys[-1]
    wd.new_goal(0.0)
    for k in range(25):  # held up by a moving obstacle the whole time
        wd.hold(k * 0.1)
        assert wd.observe(k * 0.1, (0.0, 0.0), 10.0, True) is None
    wd.new_goal(0.0)
    whys = [wd.observe(k * 0.1, (0.01 * k, 0.0), 10.0, False) for k in range(15)]
    assert whys[10] is None and whys[-1] == "no valid trajectory"
    assert [wd.next_recovery("x").name for _ in range(2)] == list(RECOVERIES[:2])
    assert wd.next_recovery("x") is None  # max_recoveries used up
    wd.new_path(10.0)
    wd.observe(5.0, (0.0, 0.0), 9.5, True)  # half a metre along the path is not progress enough
    assert wd.next_recovery("x") is None
    wd.observe(5.0, (0.0, 0.0), 8.0, True)  # a metre of progress resets the count
    assert wd.next_recovery("x") is not None
