"""A speed limit for blind corners: drive no faster than lets the robot stop before something it cannot see yet.

The DWA keeps clear of what the laser has seen. An obstacle hidden behind a wall's corner is seen only when it
comes out, and at full speed the robot may then be too close to stop (a shuttle coming out of a side street
1.3 s before contact, in one suite run). So, each control step:

1. **Where could something come out?** Every free cell within ``radius`` whose centre the robot sees (the
   straight line to it crosses no blocked cell) is *visible*. A free cell that is not visible but shares an
   edge with a visible one is where a hidden obstacle would come into view; the midpoint of that edge is an
   *emergence point*. Cells hidden behind a wall with no visible free neighbour are not: whatever is there
   must first come round into one that is.
2. **How fast may the robot go?** At speed v the robot notices an emerging obstacle after
   ``reaction_time`` and then brakes at ``acc_lim_x``, straight ahead, to a stop at ``T(v) = t_r + v / a``.
   By time t after it came out, an obstacle moving at ``obstacle_vel`` may be anywhere within
   ``obstacle_vel t`` of its emergence point. The speed is safe when, at every t until the robot stops, every
   emergence point is farther than that (plus ``clearance``, the robot's and the obstacle's radii) from
   where the robot is at t: nothing that comes out now can touch the robot while it still moves. (Checking
   the whole braking segment against the whole braking time instead would also forbid passing an opening
   at the robot's side, which the robot is past before anything from there could reach it.) Points behind
   the robot are left out: an obstacle that catches it up from behind is not one it drives into.
   The limit is the largest v such that every speed up to v is safe: a faster robot may be past a point
   sooner, so safety need not shrink steadily with v, and the robot slowing down passes all speeds below.

The limit is a cap on the DWA's window, never below the braking the limits allow. ``min_vel`` is a floor: the
limit takes the top off the speed at blind corners, and below the floor the robot relies on seeing what comes
out and braking (without a floor it would stop in every doorway; with a low one it crawls through a cluttered
map, see docs/local-planning.md).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ibjps.local.costmap import world_to_grid
from ibjps.path.los import dda_start, dda_step


@njit(cache=True)
def _sees(blocked, ax, ay, ex, ey):
    """The straight line from (ax, ay) to the centre of cell (ex, ey) (grid units) crosses no blocked cell."""
    H, W = blocked.shape
    dx, dy = ex - ax, ey - ay
    ix, iy, sx, sy, tdx, tdy, tx, ty = dda_start(ax, ay, dx, dy)
    # the robot's own cell never hides anything (it may be a sensed cell the robot stands beside)
    for _ in range(abs(ex - ix) + abs(ey - iy) - 1):
        ix, iy, tx, ty = dda_step(ix, iy, sx, sy, tdx, tdy, tx, ty)
        if not (0 <= ix < W and 0 <= iy < H) or blocked[iy, ix]:
            return False
    return True


@njit(cache=True)
def emergence_points(blocked, gx, gy, radius):
    """(K, 2) grid-unit points where an obstacle hidden from (gx, gy) would come into view: midpoints of the
    edges between a visible free cell and a hidden free one, both within ``radius`` cells (see module doc)."""
    H, W = blocked.shape
    x0 = max(0, int(math.floor(gx - radius)))
    x1 = min(W - 1, int(math.ceil(gx + radius)))
    y0 = max(0, int(math.floor(gy - radius)))
    y1 = min(H - 1, int(math.ceil(gy + radius)))
    nx, ny = x1 - x0 + 1, y1 - y0 + 1
    # 0 = blocked or out of reach, 1 = visible, 2 = hidden
    state = np.zeros((max(ny, 0), max(nx, 0)), dtype=np.uint8)
    r2 = radius * radius
    for y in range(y0, y1 + 1):
        for x in range(x0, x1 + 1):
            if blocked[y, x] or (x - gx) ** 2 + (y - gy) ** 2 > r2:
                continue
            state[y - y0, x - x0] = 1 if _sees(blocked, gx, gy, x, y) else 2
    out = np.empty((4 * nx * ny, 2))
    k = 0
    for y in range(ny):
        for x in range(nx):
            if state[y, x] != 2:
                continue
            for ddx, ddy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                u, w = x + ddx, y + ddy
                if 0 <= u < nx and 0 <= w < ny and state[w, u] == 1:
                    out[k, 0] = x0 + x + 0.5 * ddx
                    out[k, 1] = y0 + y + 0.5 * ddy
                    k += 1
    return out[:k].copy()


@njit(cache=True)
def _safe(px, py, v, obstacle_vel, reaction_time, decel, clearance):
    """Braking from speed v, the robot cannot be touched while it still moves by an obstacle that comes out of
    any emergence point now (robot frame: px ahead, py to the left) at ``obstacle_vel``."""
    if v <= 0.0:
        return True  # a robot that stands still drives into nothing
    t_stop = reaction_time + v / decel
    n = 64
    # between two samples the gap (distance - clearance - obstacle_vel t) falls by at most (v + obstacle_vel)
    # times the half-step: that much is kept in hand
    slack = 0.5 * (v + obstacle_vel) * t_stop / n
    for k in range(n + 1):
        t = t_stop * k / n
        if t <= reaction_time:
            d = v * t
        else:
            tb = t - reaction_time
            d = v * reaction_time + v * tb - 0.5 * decel * tb * tb
        reach = clearance + obstacle_vel * t + slack
        for i in range(px.shape[0]):
            a = px[i]
            if a < -clearance:
                continue
            if math.hypot(a - d, py[i]) < reach:
                return False
    return True


@njit(cache=True)
def _largest_safe_speed(px, py, v_max, obstacle_vel, reaction_time, decel, clearance):
    """The largest v such that every speed in [0, v] is safe: a scan in 0.05 m/s steps, then bisection in the
    last step (safety need not be monotone in v: a faster robot may be past a point sooner)."""
    n = max(1, int(math.ceil(v_max / 0.05)))
    lo = 0.0
    for k in range(1, n + 1):
        v = v_max * k / n
        if not _safe(px, py, v, obstacle_vel, reaction_time, decel, clearance):
            hi = v
            for _ in range(20):
                mid = 0.5 * (lo + hi)
                if _safe(px, py, mid, obstacle_vel, reaction_time, decel, clearance):
                    lo = mid
                else:
                    hi = mid
            return lo
        lo = v
    return v_max


def reach_radius(v_max: float, obstacle_vel: float, reaction_time: float, decel: float, clearance: float) -> float:
    """Metres beyond which no emergence point limits the speed below ``v_max``: the braking distance plus what
    the obstacle covers while the robot brakes, plus the clearance."""
    return (v_max * reaction_time + v_max * v_max / (2 * decel) + obstacle_vel * (reaction_time + v_max / decel)
            + clearance)


def blind_speed_limit(blocked: np.ndarray, tf: np.ndarray, pose, *, v_max: float, decel: float, obstacle_vel: float,
                      reaction_time: float, clearance: float, min_vel: float = 0.0) -> tuple[float, np.ndarray]:
    """``(limit, points)``: the largest forward speed (m/s, at most ``v_max``, at least ``min_vel``) at which the
    robot at ``pose`` = (x, y, yaw) can stop before an obstacle that comes into view at speed ``obstacle_vel``
    reaches it, and the emergence points (K, 2, world metres) that set it. ``blocked`` (H, W) is what hides
    things (the static map and the sensed static obstacles); ``tf`` the local map's transform."""
    if obstacle_vel <= 0 or v_max <= 0:
        return float(v_max), np.empty((0, 2))
    x, y, yaw = (float(c) for c in pose)
    res = float(tf[4])
    radius = reach_radius(v_max, obstacle_vel, reaction_time, decel, clearance) / res + 1.0
    gx, gy = world_to_grid(x, y, tf)
    pts = emergence_points(blocked, gx, gy, radius)
    if len(pts) == 0:
        return float(v_max), np.empty((0, 2))
    # grid -> world, then into the robot's frame
    c, s, h = tf[2], tf[3], tf[5]
    u, w = (pts[:, 0] + 0.5) * res, (h - pts[:, 1] - 0.5) * res
    wx, wy = tf[0] + c * u - s * w, tf[1] + s * u + c * w
    dx, dy = wx - x, wy - y
    ahead = np.ascontiguousarray(math.cos(yaw) * dx + math.sin(yaw) * dy)
    left = np.ascontiguousarray(-math.sin(yaw) * dx + math.cos(yaw) * dy)
    limit = _largest_safe_speed(ahead, left, float(v_max), float(obstacle_vel), float(reaction_time), float(decel),
                                float(clearance))
    return max(float(limit), min(float(min_vel), float(v_max))), np.stack([wx, wy], axis=1)
