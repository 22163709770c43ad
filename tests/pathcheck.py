"""Path validity checks shared by the tests (independent of the planners' code)."""

from __future__ import annotations

import numpy as np


def check_grid_path(blocked, waypoints, start, goal, corner_cutting=False):
    """Assert: endpoints right; consecutive waypoints joined by straight 8-direction runs over free cells,
    diagonal steps legal under the corner rule. Returns the length recomputed step by step."""
    w = np.asarray(waypoints)
    assert tuple(w[0]) == tuple(start) and tuple(w[-1]) == tuple(goal)
    h, wd = blocked.shape
    total = 0.0
    for (ax, ay), (bx, by) in zip(w[:-1], w[1:], strict=True):
        dx, dy = bx - ax, by - ay
        assert dx == 0 or dy == 0 or abs(dx) == abs(dy), f"segment {ax, ay}->{bx, by} is not an 8-direction run"
        n = max(abs(dx), abs(dy))
        assert n > 0, "repeated waypoint"
        sx, sy = np.sign(dx), np.sign(dy)
        x, y = ax, ay
        for _ in range(n):
            nx, ny = x + sx, y + sy
            assert 0 <= nx < wd and 0 <= ny < h and not blocked[ny, nx], f"step into blocked/off-map {nx, ny}"
            if sx and sy:
                a, b = not blocked[y, nx], not blocked[ny, x]
                assert (a or b) if corner_cutting else (a and b), f"corner cut at {x, y}->{nx, ny}"
                total += np.sqrt(2.0)
            else:
                total += 1.0
            x, y = nx, ny
    return total


def segment_touches_blocked(blocked, a, b):
    """Brute force, exact: does the segment between cell centres a and b touch (closed squares) a blocked
    cell, or leave the map? Clips the segment against every blocked square in its bounding box with
    rational arithmetic (Liang-Barsky); independent of ibjps.path.los."""
    from fractions import Fraction as F

    h, w = blocked.shape
    (ax, ay), (bx, by) = (int(v) for v in a), (int(v) for v in b)
    if not (0 <= ax < w and 0 <= ay < h and 0 <= bx < w and 0 <= by < h):
        return True
    dx, dy = bx - ax, by - ay
    for cy in range(min(ay, by), max(ay, by) + 1):
        for cx in range(min(ax, bx), max(ax, bx) + 1):
            if not blocked[cy, cx]:
                continue
            lo, hi = F(0), F(1)
            ok = True
            for p0, d, c in ((ax, dx, cx), (ay, dy, cy)):
                qmin, qmax = F(2 * c - 1, 2), F(2 * c + 1, 2)
                if d == 0:
                    if not (qmin <= p0 <= qmax):
                        ok = False
                        break
                else:
                    t1, t2 = (qmin - p0) / d, (qmax - p0) / d
                    if t1 > t2:
                        t1, t2 = t2, t1
                    lo, hi = max(lo, t1), min(hi, t2)
            if ok and lo <= hi:
                return True
    return False
