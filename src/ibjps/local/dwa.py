"""The Dynamic Window Approach of the paper's Sec. 3.4, scored with its Eq. (8).

One control step, top to bottom:

1. **Window.** From the current twist (v0, w0), the acceleration limits reach
   ``[v0 - acc_lim_x T, v0 + acc_lim_x T] x [w0 - acc_lim_theta T, w0 + acc_lim_theta T]`` in one control
   period T, intersected with the speed limits and the wheel-speed limit of Eq. (7).
2. **Samples.** ``vx_samples x vth_samples`` (v, w) pairs on a grid over the window (w = 0 included when the
   window contains it), plus ``ramp_vx_samples x ramp_vth_samples`` *ramp* samples: target twists over the
   whole velocity range, approached at the acceleration limits. A ramp sample's command is the window's
   edge towards its target.
3. **Roll-out.** Every window pair is driven at constant (v, w) for ``sim_time`` seconds in ``sim_steps``
   exact arc steps; a ramp sample starts at its command and keeps accelerating towards its target over the
   horizon (the trajectory-rollout sampling of ROS's base_local_planner). All samples run in one compiled
   loop. Why ramps: a constant-twist trajectory from a standstill crawls, so in front of an obstacle
   shuttling across the path every window trajectory lingers in its lane and is ruled out; "start now and
   accelerate through the gap" is a trajectory the robot can drive, and only a ramp sample describes it.
4. **Safety.** A trajectory is discarded when the robot's collision circles come closer to a blocked cell
   (or the map edge) than their radius anywhere on the horizon. The test is exact: the motion between two
   steps is an arc whose chord is tested against the blocked squares (segment-to-square distance), with
   the arc's sagitta added. Because ``sim_time`` is at least the braking time ``max_vel_x / acc_lim_x``
   (checked), every kept trajectory can also brake to a stop on its own arc before an obstacle: the kept
   set lies inside Fox, Burgard and Thrun's admissible velocities. (A ramp sample is kept only when braking
   from its command to a stop on the command's arc is clear too, :func:`brake_free`: the robot sent that
   command can always stop as :meth:`DWAPlanner.brake` does. Asking the constant command to be clear for
   the whole horizon instead, as before, ruled out every ramp that slows down where the window's
   constant twists run into something -- in a dead end, or evading at a lane's end.) The exact test runs
   in order of cost and stops at the first trajectory that passes (see :func:`evaluate`). A robot already
   closer than the margin may keep or widen the gap it has, not narrow it (:meth:`DWAPlanner.circles_at`).
5. **Score.** ``G(v, w) = tau (alpha Heading + beta Goal + gamma Path + sigma Occ)`` (Eq. 8), each term
   scaled to [0, 1] by a fixed normaliser (not by the spread of the current samples, which would magnify
   meaningless differences):

   - Heading: ``|angle from the final yaw to the local goal| / pi``;
   - Goal: distance from the trajectory end to the local goal / reach, reach = ``max_vel_x * sim_time``,
     measured *along the path*: from the end to the nearest point of the path, then along the path to the
     local goal (the last point of ``path_xy``). The straight-line distance would make the robot slow down
     and stop at every intermediate local goal (a constant-velocity trajectory that ends on it is the
     best), creeping towards a goal that only moves on once it is reached; along the path, driving on
     keeps paying until the real goal;
   - Path: distance from the trajectory end to the global path (polyline) / reach;
   - Occ: ``(occ_range - min(c, occ_range)) / occ_range``, c the smallest gap between the robot and an
     obstacle over the trajectory.

   The smallest G wins. With no trajectory left the robot brakes at its limits along its current arc
   (``status = "no_trajectory"``), which the window guarantees is possible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ibjps.local.costmap import SQRT1_2, LocalMap, point_clearance, segment_clearance, segment_projection, world_to_grid
from ibjps.local.params import DWAParams
from ibjps.local.robot import FourWheelDiffDrive
from ibjps.path.metrics import arc_lengths


@njit(cache=True, inline="always")
def _bilinear(f, gx, gy):
    H, W = f.shape
    x = min(max(gx, 0.0), W - 1.0)
    y = min(max(gy, 0.0), H - 1.0)
    x0 = min(int(x), W - 2) if W > 1 else 0
    y0 = min(int(y), H - 2) if H > 1 else 0
    x1 = min(x0 + 1, W - 1)
    y1 = min(y0 + 1, H - 1)
    fx = x - x0
    fy = y - y0
    return ((1 - fy) * ((1 - fx) * f[y0, x0] + fx * f[y0, x1]) + fy * ((1 - fx) * f[y1, x0] + fx * f[y1, x1]))


@njit(cache=True, inline="always")
def _advance(x, y, th, v, w, dt):
    if abs(w) < 1e-9:
        return x + v * dt * math.cos(th), y + v * dt * math.sin(th), th
    r = v / w
    th1 = th + w * dt
    return x + r * (math.sin(th1) - math.sin(th)), y - r * (math.cos(th1) - math.cos(th)), th1


@njit(cache=True, inline="always")
def _toward(a, b, step):
    """``a`` moved towards ``b`` by at most ``step``."""
    if b > a + step:
        return a + step
    if b < a - step:
        return a - step
    return b



@njit(cache=True, inline="always")
def _advance_sc(x, y, th, s, c, v, w, dt):
    """:func:`_advance` given ``s, c = sin(th), cos(th)``, also returning those of the new yaw (the same
    numbers, each sine and cosine computed once)."""
    if abs(w) < 1e-9:
        return x + v * dt * c, y + v * dt * s, th, s, c
    th1 = th + w * dt
    s1, c1 = math.sin(th1), math.cos(th1)
    x1, y1 = _arc_to(x, y, s, c, s1, c1, v, w, dt)
    return x1, y1, th1, s1, c1


@njit(cache=True, inline="always")
def _arc_to(x, y, s, c, s1, c1, v, w, dt):
    """The position :func:`_advance` reaches, given the sines and cosines of the yaw before and after."""
    if abs(w) < 1e-9:
        return x + v * dt * c, y + v * dt * s
    r = v / w
    return x + r * (s1 - s), y - r * (c1 - c)


#: distinct angular speeds whose yaw sequences :func:`evaluate` keeps (the window has vth_samples of them)
MAX_SHARED_W = 64

#: how much nearer than it already is a robot inside its safety margin may come (m; see circles_at)
MARGIN_SLACK_M = 0.005


@njit(cache=True)
def profile_free(x0, y0, th0, v0, w0, vt, wt, dv, dw, dt, steps, circles, blocked, dist_lb, tf):
    """Exact collision test of one trajectory that starts at the twist (v0, w0) and changes it towards
    (vt, wt) by at most (dv, dw) per step (constant when they are equal). Within a step the twist is
    constant, so every circle's motion is an arc of length ``step``; its chord is tested exactly against the
    blocked squares (and the map edge) and the arc's sagitta (step^2 / 8R <= step * |w| dt / 8) is added to
    the radius. Also True when the start pose itself is clear of obstacles and the trajectory never leaves
    it (v = w = 0)."""
    res = tf[4]
    x, y, th = x0, y0, th0
    for step_k in range(steps):
        v = _toward(v0, vt, dv * step_k)
        w = _toward(w0, wt, dw * step_k)
        x1, y1, th1 = _advance(x, y, th, v, w, dt)
        c0, s0 = math.cos(th), math.sin(th)
        c1, s1 = math.cos(th1), math.sin(th1)
        for k in range(circles.shape[0]):
            ox, oy, rad = circles[k, 0], circles[k, 1], circles[k, 2]
            ax, ay = world_to_grid(x + c0 * ox - s0 * oy, y + s0 * ox + c0 * oy, tf)
            bx, by = world_to_grid(x1 + c1 * ox - s1 * oy, y1 + s1 * ox + c1 * oy, tf)
            step = (abs(v) + abs(w) * math.hypot(ox, oy)) * dt
            need = rad + step * abs(w) * dt / 8.0 + 1e-9
            cx = int(math.floor(bx + 0.5))
            cy = int(math.floor(by + 0.5))
            H, W = blocked.shape
            if cx < 0 or cy < 0 or cx >= W or cy >= H or blocked[cy, cx]:
                return False
            # far from everything (the centre-distance field bounds the clearance from below): no exact test
            lb = (dist_lb[cy, cx] - math.hypot(bx - cx, by - cy) - SQRT1_2) * res - step
            if lb < need and segment_clearance(blocked, ax, ay, bx, by, need / res + 1e-6) * res < need:
                return False
        x, y, th = x1, y1, th1
    return True


@njit(cache=True)
def trajectory_free(x0, y0, th0, v, w, dt, steps, circles, blocked, dist_lb, tf):
    """Exact collision test of one constant-twist trajectory (see :func:`profile_free`)."""
    return profile_free(x0, y0, th0, v, w, v, w, 0.0, 0.0, dt, steps, circles, blocked, dist_lb, tf)


@njit(cache=True)
def brake_free(x0, y0, th0, v, w, dv, dw, dt, steps, circles, blocked, dist_lb, tf):
    """Exact collision test of braking from the twist (v, w) to a stop on its arc: both slow down in
    proportion, as fast as the limits (dv, dw) per step allow -- what :meth:`DWAPlanner.brake` commands."""
    n = max(abs(v) / dv if dv > 0.0 else 0.0, abs(w) / dw if dw > 0.0 else 0.0)
    if n <= 0.0:
        return profile_free(x0, y0, th0, 0.0, 0.0, 0.0, 0.0, dv, dw, dt, 1, circles, blocked, dist_lb, tf)
    k = min(steps, int(math.ceil(n)) + 1)
    return profile_free(x0, y0, th0, v, w, 0.0, 0.0, abs(v) / n, abs(w) / n, dt, k, circles, blocked, dist_lb, tf)


#: the step whose predicted gap, against the first step's, says how fast an evading trajectory closes in
EVADE_EARLY = 5
#: an evading trajectory's speed towards the obstacle where it first meets its prediction, m/s, costs this
#: many metres of predicted gap: if the meeting happens, the robot should be stopped or leaving
EVADE_TOWARDS = 1.0


#: slack (m) on every culling bound below, far above the rounding of the gaps it bounds
CULL_SLACK_M = 1e-6


@njit(cache=True)
def _moving_cull(x0, y0, vs, ws, vts, wts, dt, steps, circles, moving, evade, box, near, n_near):
    """The bounds :func:`evaluate` culls the moving obstacles with, for every step k and obstacle q: ``box[k, q]``
    = ``[xlo, xhi, ylo, yhi]``, the bounding box of the capsule's segment grown by the most any sample's gap
    to it subtracts (its radius + the largest circle radius + half the largest relative step) plus
    CULL_SLACK_M. A robot circle outside it by d has a gap of more than d to that capsule. ``near[k,
    :n_near[k]]``: the obstacles whose grown box some robot circle can reach at step k -- every circle stays
    within (k + 1) dt max|v| + its lever of the start (a chord is no longer than its arc); all of them when
    ``evade``, where every gap counts."""
    vmax = 0.0
    wmax = 0.0
    for i in range(vs.shape[0]):  # a twist on the way lies between the command and the target
        vmax = max(vmax, abs(vs[i]), abs(vts[i]))
        wmax = max(wmax, abs(ws[i]), abs(wts[i]))
    lever = 0.0
    rad = -1e300
    for k in range(circles.shape[0]):
        lever = max(lever, math.hypot(circles[k, 0], circles[k, 1]))
        rad = max(rad, circles[k, 2])
    for k in range(steps):
        reach = (k + 1) * dt * vmax + lever + CULL_SLACK_M
        n_near[k] = 0
        for q in range(moving.shape[0]):
            grow = moving[q, k, 4] + rad + 0.5 * (vmax + wmax * lever + moving[q, k, 5]) * dt + CULL_SLACK_M
            ax, ay, bx, by = moving[q, k, 0], moving[q, k, 1], moving[q, k, 2], moving[q, k, 3]
            b = box[k, q]
            b[0], b[1] = min(ax, bx) - grow, max(ax, bx) + grow
            b[2], b[3] = min(ay, by) - grow, max(ay, by) + grow
            ex = max(b[0] - x0, x0 - b[1], 0.0)
            ey = max(b[2] - y0, y0 - b[3], 0.0)
            if evade or math.hypot(ex, ey) <= reach:
                near[k, n_near[k]] = q
                n_near[k] += 1


@njit(cache=True)
def evaluate(x0, y0, th0, vs, ws, vts, wts, dv, dw, dt, steps, circles, blocked, dist_lb, tf, goal_x, goal_y,
             path_xy, path_s, weights, reach, occ_range, moving, evade, check_all, cost, gap_out, valid):
    """Score every sample with Eq. (8) and return the index of the cheapest collision-free one (-1 if none).

    Sample i is the command (vs[i], ws[i]) followed, step by step, by the twist moving towards the target
    (vts[i], wts[i]) by at most (dv, dw) per step: a window sample has its command as target (the classic
    constant-twist DWA trajectory), a ramp sample keeps accelerating (see :meth:`DWAPlanner.ramp_samples`).
    A ramp sample must also pass the exact test of braking to a stop on its command's arc
    (:func:`brake_free`), so that braking stays possible, as for a window sample.

    Pass 1 rolls every trajectory out and scores it; the Occ term uses an interpolated clearance (within
    about half a cell of exact) and a point in a blocked cell rules a trajectory out at once. Pass 2 runs
    the exact :func:`trajectory_free` test in order of cost and stops at the first trajectory that passes,
    so the exact test -- the expensive part near obstacles -- usually runs a few times, not for all samples.
    With ``check_all`` every sample is tested (``valid`` then describes all of them; otherwise samples
    after the chosen one keep ``valid = True`` untested). ``weights`` = (tau, alpha, beta, gamma, sigma).
    ``moving`` (K, steps, 6) ``[ax, ay, bx, by, radius, speed]`` are the predicted moving obstacles: at step
    k the obstacle is within ``radius`` of the segment a-b, and none of its points is faster than ``speed``
    (see :mod:`~ibjps.local.predictor`). A trajectory that meets one at the same time is ruled out --
    unless ``evade``: then all of them meet one (the obstacle is coming at the robot) and the trajectory
    that keeps the largest predicted gap wins (slower preferred, and above all slow towards the obstacle
    where it first meets its prediction: if they meet, the robot is stopped or leaving), Eq. (8) breaking
    ties. Allocation-free apart from the sort order."""
    res = tf[4]
    n = vs.shape[0]
    nm = moving.shape[0]
    nc = circles.shape[0]
    H, W = blocked.shape
    # each circle's lever (how fast it moves with w), and the culling of the moving obstacles (see
    # _moving_cull): a robot circle outside an obstacle's grown box at a step cannot meet it there
    lever = np.empty(nc)
    for k in range(nc):
        lever[k] = math.hypot(circles[k, 0], circles[k, 1])
    box = np.empty((steps, nm, 4))
    near = np.empty((steps, nm), dtype=np.int64)
    n_near = np.empty(steps, dtype=np.int64)
    _moving_cull(x0, y0, vs, ws, vts, wts, dt, steps, circles, moving, evade, box, near, n_near)
    # a constant-twist trajectory's yaw, step by step, depends on w alone: the sines and cosines are worked
    # out once per w (shared by the window's vx_samples speeds), with the same arithmetic as _advance_sc
    shared_w = np.empty(MAX_SHARED_W)
    yaw = np.empty((MAX_SHARED_W, steps, 3))
    n_shared = 0
    s0, c0 = math.sin(th0), math.cos(th0)
    for i in range(n):
        x, y, th = x0, y0, th0
        s, c = s0, c0
        row = -1
        if vs[i] == vts[i] and ws[i] == wts[i]:
            for j in range(n_shared):
                if shared_w[j] == ws[i]:
                    row = j
                    break
            if row < 0 and n_shared < MAX_SHARED_W:
                row = n_shared
                n_shared += 1
                shared_w[row] = ws[i]
                t_, s_, c_ = th0, s0, c0
                for step_k in range(steps):
                    _, _, t_, s_, c_ = _advance_sc(0.0, 0.0, t_, s_, c_, 0.0, ws[i], dt)
                    yaw[row, step_k, 0], yaw[row, step_k, 1], yaw[row, step_k, 2] = t_, s_, c_
        ok = True
        best_gap = occ_range
        dyn_hit = (steps + 1) * dt  # time of the first predicted meeting with a moving obstacle
        dyn_gap = 1e9  # smallest predicted gap to a moving obstacle (for evading)
        gap_first = 1e9  # ... at the first step, and at step EVADE_EARLY (how fast it closes in, for evading)
        gap_early = 1e9
        meet_towards = 0.0  # speed towards the obstacle at the first predicted meeting (for evading)
        for step_k in range(steps):
            v = _toward(vs[i], vts[i], dv * step_k)
            w = _toward(ws[i], wts[i], dw * step_k)
            if row >= 0:
                th, s1, c1 = yaw[row, step_k, 0], yaw[row, step_k, 1], yaw[row, step_k, 2]
                x, y = _arc_to(x, y, s, c, s1, c1, v, w, dt)
                s, c = s1, c1
            else:
                x, y, th, s, c = _advance_sc(x, y, th, s, c, v, w, dt)
            tk = (step_k + 1) * dt
            # evading, every gap counts towards the smallest (a culled one is larger than the smallest so far
            # and positive); at the steps whose gaps measure the closing-in, none is culled
            cull_above = 0.0
            if evade:
                cull_above = 1e300 if step_k == 0 or step_k == EVADE_EARLY else max(dyn_gap, 0.0)
            for k in range(nc):
                ox, oy, rad = circles[k, 0], circles[k, 1], circles[k, 2]
                px = x + c * ox - s * oy
                py = y + s * ox + c * oy
                # static obstacles first: a point in a blocked cell (or off the map) rules the trajectory out
                # whatever the moving ones do (and an invalid trajectory's evading terms are never read)
                gx, gy = world_to_grid(px, py, tf)
                cx = int(math.floor(gx + 0.5))
                cy = int(math.floor(gy + 0.5))
                if cx < 0 or cy < 0 or cx >= W or cy >= H or blocked[cy, cx]:
                    ok = False
                    break
                # the Occ term's clearance: the centre-distance field less half a cell, interpolated
                approx = (_bilinear(dist_lb, gx, gy) - 0.5) * res - rad
                if approx < best_gap:
                    best_gap = max(approx, 0.0)
                for j in range(n_near[step_k]):
                    q = near[step_k, j]
                    # outside the grown box by more than cull_above: the gap is larger (see _moving_cull)
                    b = box[step_k, q]
                    if max(b[0] - px, px - b[1], b[2] - py, py - b[3]) > cull_above:
                        continue
                    # the obstacle is within moving[q, step_k, 4] of the segment a-b at this step
                    ax, ay = moving[q, step_k, 0], moving[q, step_k, 1]
                    ex, ey = moving[q, step_k, 2] - ax, moving[q, step_k, 3] - ay
                    u = segment_projection(px, py, ax, ay, ex, ey)
                    # between two steps the two move apart by at most `rel`; half of it on the radius keeps
                    # them apart in between as well
                    rel = (abs(v) + abs(w) * lever[k] + moving[q, step_k, 5]) * dt
                    gap_q = math.hypot(px - ax - u * ex, py - ay - u * ey) - (moving[q, step_k, 4] + rad + 0.5 * rel)
                    if gap_q < dyn_gap:
                        dyn_gap = gap_q
                    if step_k == 0 and gap_q < gap_first:
                        gap_first = gap_q
                    if step_k == EVADE_EARLY and gap_q < gap_early:
                        gap_early = gap_q
                    if gap_q < 0.0 and dyn_hit > tk:
                        dyn_hit = tk
                        dx, dy = ax + u * ex - px, ay + u * ey - py
                        dn = math.hypot(dx, dy)
                        meet_towards = abs(v) if dn < 1e-9 else max(0.0, v * (c * dx + s * dy) / dn)
                        if not evade:
                            ok = False
                            break
                if not ok:
                    break
            if not ok:
                break
        valid[i] = ok
        gap_out[i] = best_gap if ok else 0.0
        if not ok:
            cost[i] = np.inf
            continue
        dgx, dgy = goal_x - x, goal_y - y
        dgoal = math.hypot(dgx, dgy)
        heading = 0.0
        if dgoal > 1e-6:
            a = math.atan2(dgy, dgx) - th
            heading = abs(math.atan2(math.sin(a), math.cos(a))) / math.pi
        # Path: distance to the nearest point of the path polyline; Goal: the path's length from that
        # point on to the local goal (the last point), plus the distance to it -- see the module doc
        dpath = dgoal
        remaining = dgoal
        m = path_xy.shape[0]
        for j in range(m - 1):
            ax, ay = path_xy[j, 0], path_xy[j, 1]
            ex, ey = path_xy[j + 1, 0] - ax, path_xy[j + 1, 1] - ay
            u = segment_projection(x, y, ax, ay, ex, ey)
            d = math.hypot(x - ax - u * ex, y - ay - u * ey)
            if d < dpath:
                dpath = d
                remaining = d + path_s[m - 1] - (path_s[j] + u * (path_s[j + 1] - path_s[j]))
        if m == 1:
            dpath = math.hypot(x - path_xy[0, 0], y - path_xy[0, 1])
        dgoal = remaining
        occ = (occ_range - best_gap) / occ_range
        cost[i] = weights[0] * (weights[1] * heading + weights[2] * dgoal / reach + weights[3] * dpath / reach
                                + weights[4] * occ)
        if evade:  # keep as far from the predicted obstacles as the window allows, and slow down: a metre
            # per second forward is worth 0.3 m of predicted gap (the prediction is least sure far ahead);
            # and do not close in on one over the next steps (the prediction is surest there): a metre of
            # gap lost by then costs a metre of the smallest gap
            closing = max(0.0, gap_first - gap_early) if steps > EVADE_EARLY else 0.0
            # and above all put the first predicted meeting off as long as possible (time to collision, as
            # velocity-obstacle methods rank unavoidable meetings), weights[5] metres of gap per second
            ttc = min(dyn_hit, steps * dt)
            cost[i] -= 1e3 * (dyn_gap + weights[5] * ttc - 0.3 * max(vs[i], 0.0) - closing
                              - EVADE_TOWARDS * meet_towards)
    order = np.argsort(cost)
    chosen = -1
    for r in range(n):
        i = order[r]
        if not valid[i]:
            break  # the rest are infinite
        if chosen >= 0 and not check_all:
            break
        free = profile_free(x0, y0, th0, vs[i], ws[i], vts[i], wts[i], dv, dw, dt, steps, circles, blocked,
                            dist_lb, tf)
        if free and (vts[i] != vs[i] or wts[i] != ws[i]):
            free = brake_free(x0, y0, th0, vs[i], ws[i], dv, dw, dt, steps, circles, blocked, dist_lb, tf)
        if free:
            if chosen < 0:
                chosen = i
        else:
            valid[i] = False
            cost[i] = np.inf
            gap_out[i] = 0.0
    return chosen


@dataclass(frozen=True)
class DWAResult:
    """One DWA decision. ``v``, ``w`` are the command (m/s, rad/s); the arrays describe every sample."""

    v: float
    w: float
    #: "ok" (a trajectory was chosen), "evade" (every trajectory meets a moving obstacle: the one that meets
    #: it latest) or "no_trajectory" (all collide with static obstacles: braking command).
    status: str
    #: (N,) sampled linear / angular velocity commands, their cost G (inf = discarded) and validity.
    samples_v: np.ndarray
    samples_w: np.ndarray
    cost: np.ndarray
    valid: np.ndarray
    #: smallest gap (m) between robot and obstacles along the chosen trajectory (0 without one).
    gap_m: float
    #: the window ``(v_lo, v_hi, w_lo, w_hi)``.
    window: tuple[float, float, float, float]
    #: every sample had the exact collision test (else ``valid`` is exact only up to the chosen one).
    checked_all: bool = False
    #: (N,) the twist each sample's trajectory accelerates towards (equal to the command for a window
    #: sample; see :meth:`DWAPlanner.ramp_samples`); None = all constant.
    samples_vt: np.ndarray | None = None
    samples_wt: np.ndarray | None = None
    #: index of the chosen sample (-1 when braking).
    chosen: int = -1

    @property
    def n_valid(self) -> int:
        return int(np.count_nonzero(self.valid))


class DWAPlanner:
    """The DWA of Eq. (8) for a :class:`FourWheelDiffDrive`; plain arrays in, a :class:`DWAResult` out."""

    def __init__(self, robot: FourWheelDiffDrive | None = None, params: DWAParams | None = None):
        self.robot = robot or FourWheelDiffDrive()
        self.params = params or DWAParams()
        if self.params.sim_time + 1e-12 < self.robot.max_vel_x / self.robot.acc_lim_x:
            raise ValueError(f"sim_time ({self.params.sim_time} s) must be at least the braking time max_vel_x / "
                             f"acc_lim_x = {self.robot.max_vel_x / self.robot.acc_lim_x:g} s, or a kept trajectory "
                             "might not be able to stop before an obstacle")
        # the safety margin widens every collision circle: one number, kept everywhere the circles are used
        circles = self.robot.collision_circles()
        circles[:, 2] += self.params.safety_margin
        self.circles = np.ascontiguousarray(circles)
        p = self.params
        self.weights = np.array([p.tau, p.heading_weight, p.goal_weight, p.path_weight, p.occdist_weight,
                                 p.evade_ttc_weight])
        self.reach = self.robot.max_vel_x * p.sim_time

    def circles_at(self, blocked: np.ndarray, dist_lb: np.ndarray, tf, pose) -> np.ndarray:
        """The collision circles for the robot at ``pose`` on the map ``(blocked, dist_lb)`` of
        :meth:`LocalMap.arrays` (``tf`` its transform): its radius plus ``safety_margin``, except that
        when it stands closer than that to an obstacle (put there, or pushed by what the controller cannot
        foresee), the margin shrinks to the gap it has. A trajectory may then keep or widen that gap but not
        narrow it; with the full margin every trajectory, even turning on the spot, is discarded and the
        robot can never move away (a robot 0.27 m from a wall, radius 0.25 m, stood still for good)."""
        x, y, th = (float(c) for c in pose)
        c, s = math.cos(th), math.sin(th)
        base = self.robot.collision_circles()
        margin = self.params.safety_margin
        cap = (float(base[:, 2].max()) + margin) / tf[4] + 2.0
        gap = math.inf
        for ox, oy, rad in base:
            gx, gy = world_to_grid(x + c * ox - s * oy, y + s * ox + c * oy, tf)
            gap = min(gap, point_clearance(blocked, dist_lb, gx, gy, cap) * tf[4] - rad)
        if gap >= margin + 1e-6:  # (a robot stopped just at the margin counts as inside it)
            return self.circles
        # less a few millimetres: a robot turned to within a hundredth of a radian of "along the wall" still
        # closes in a little on the way; it never comes nearer than its radius
        base[:, 2] += max(0.0, gap - MARGIN_SLACK_M)
        return np.ascontiguousarray(base)

    def window(self, v0: float, w0: float) -> tuple[float, float, float, float]:
        """The dynamic window ``(v_lo, v_hi, w_lo, w_hi)`` reachable from ``(v0, w0)`` in one period."""
        r, T = self.robot, self.params.control_period
        v0 = float(v0) if math.isfinite(v0) else 0.0
        w0 = float(w0) if math.isfinite(w0) else 0.0
        # below min_vel_x (backing off in a recovery) the window may keep the current reverse speed, so it
        # always contains what the base can really do next
        v_lo = max(min(r.min_vel_x, v0), v0 - r.acc_lim_x * T)
        v_hi = min(max(r.max_vel_x, v0), v0 + r.acc_lim_x * T)
        w_lo = max(-r.max_vel_theta, w0 - r.acc_lim_theta * T)
        w_hi = min(r.max_vel_theta, w0 + r.acc_lim_theta * T)
        if w_lo > w_hi:
            w_lo = w_hi = max(-r.max_vel_theta, min(r.max_vel_theta, w0))
        return v_lo, v_hi, w_lo, w_hi

    def samples(self, v0: float, w0: float, v_min: float | None = None,
                v_cap: float | None = None) -> tuple[np.ndarray, np.ndarray, tuple]:
        """The (v, w) samples of the window that the wheels can drive (flat arrays) and the window
        (``v_min`` lowers its linear bound, for backing away from a moving obstacle; ``v_cap`` lowers its upper
        bound, never below what braking at the limit reaches)."""
        p = self.params
        win = self.window(v0, w0)
        if v_min is not None:
            win = (min(win[0], v_min), *win[1:])
        if v_cap is not None:
            win = (win[0], max(win[0], min(win[1], v_cap)), *win[2:])
        v_lo, v_hi, w_lo, w_hi = win
        vs = np.linspace(v_lo, v_hi, p.vx_samples)
        ws = np.linspace(w_lo, w_hi, p.vth_samples)
        if w_lo <= 0.0 <= w_hi:  # driving straight must be a choice
            ws[np.argmin(np.abs(ws))] = 0.0
        V, W = np.meshgrid(vs, ws, indexing="ij")
        V, W = V.ravel(), W.ravel()
        ok = self.robot.feasible(V, W)
        if not ok.any():  # wheel limits cut the whole window: keep the samples scaled onto the limit
            pairs = np.array([self.robot.clamp(a, b) for a, b in zip(V, W, strict=True)])
            V, W = pairs[:, 0], pairs[:, 1]
            ok = np.ones(V.shape, dtype=bool)
        return np.ascontiguousarray(V[ok]), np.ascontiguousarray(W[ok]), win

    def ramp_samples(self, v0: float, w0: float, v_min: float | None = None, v_cap: float | None = None):
        """``(commands_v, commands_w, targets_v, targets_w)`` of the ramp samples: ``ramp_vx_samples x
        ramp_vth_samples`` targets over the whole velocity range (forward speeds from ``min_vel_x``, or
        ``v_min`` when given, to ``max_vel_x`` or ``v_cap``), each commanded as the window's edge towards it (one period
        of full acceleration on each axis). Targets the window already reaches are window samples and
        left out, and so are targets the wheels cannot follow to: the twists on the way stay inside the box
        spanned by command and target, so its corners are checked."""
        p, r, T = self.params, self.robot, self.params.control_period
        empty = np.empty(0)
        if p.ramp_vx_samples == 0 or p.ramp_vth_samples == 0:
            return empty, empty, empty, empty
        v0 = float(v0) if math.isfinite(v0) else 0.0
        w0 = float(w0) if math.isfinite(w0) else 0.0
        lo = r.min_vel_x if v_min is None else min(r.min_vel_x, v_min)
        hi = r.max_vel_x if v_cap is None else max(lo, min(r.max_vel_x, v_cap))
        VT, WT = np.meshgrid(np.linspace(lo, hi, p.ramp_vx_samples),
                             np.linspace(-r.max_vel_theta, r.max_vel_theta, p.ramp_vth_samples), indexing="ij")
        VT, WT = VT.ravel(), WT.ravel()
        dv, dw = r.acc_lim_x * T, r.acc_lim_theta * T
        V = v0 + np.clip(VT - v0, -dv, dv)
        W = w0 + np.clip(WT - w0, -dw, dw)
        keep = ((np.abs(VT - v0) > dv + 1e-12) | (np.abs(WT - w0) > dw + 1e-12))
        for a, b in ((V, W), (V, WT), (VT, W), (VT, WT)):
            keep &= r.feasible(a, b)
        return V[keep], W[keep], VT[keep], WT[keep]

    def brake(self, v0: float, w0: float) -> tuple[float, float]:
        """The command that slows (v0, w0) towards a stop as fast as the limits allow, on the same arc (both
        scaled by one factor): the arc the robot is on was checked free, a different one was not."""
        r, T = self.robot, self.params.control_period
        v0 = float(v0) if math.isfinite(v0) else 0.0
        w0 = float(w0) if math.isfinite(w0) else 0.0
        f = 0.0
        if abs(v0) > 0:
            f = max(f, 1.0 - r.acc_lim_x * T / abs(v0))
        if abs(w0) > 0:
            f = max(f, 1.0 - r.acc_lim_theta * T / abs(w0))
        return v0 * f, w0 * f

    def compute(self, local_map: LocalMap, pose, velocity, local_goal, path_xy, moving=None,
                check_all: bool = False, exclude=None, v_cap: float | None = None) -> DWAResult:
        """Choose the next command for the robot at ``pose`` = (x, y, yaw) moving at ``velocity`` = (v, w),
        heading for ``local_goal`` (x, y) and following ``path_xy`` (M, 2) (all world metres). With
        ``check_all`` every sample gets the exact collision test (for plots and tests; the choice is the
        same). ``moving``: the moving obstacles to keep clear of over the horizon, either predicted, (K,
        sim_steps, 6) as :mod:`~ibjps.local.predictor` gives them, or (K, 5) ``[x, y, vx, vy,
        radius]``, then predicted at constant velocity (with the ``moving_uncertainty`` growth);
        ``exclude`` the sensed cells they occupy, which are then predicted rather than treated as walls.
        ``v_cap``: a forward speed the samples may not exceed (the blind-corner limit), except where the
        window cannot brake below it in one period, and except when every capped trajectory meets a moving
        obstacle: then the whole window is tried, and evading is never capped."""
        x0, y0, th0 = (float(c) for c in pose)
        v0, w0 = (float(c) for c in velocity)
        if not all(math.isfinite(c) for c in (x0, y0, th0)):
            raise ValueError(f"the robot pose must be finite, got {tuple(pose)}")
        V, W, VT, WT, win = self._all_samples(v0, w0, v_cap=v_cap)
        blocked, dist = local_map.arrays(exclude)
        circles = self.circles_at(blocked, dist, local_map.tf, (x0, y0, th0))
        path = np.ascontiguousarray(np.asarray(path_xy, dtype=np.float64).reshape(-1, 2))
        if len(path) == 0:
            path = np.array([[float(c) for c in local_goal]])
        path_s = arc_lengths(path)
        moving = self.predicted(moving)
        gx, gy = (float(c) for c in local_goal)
        n = len(V)
        cost = np.empty(n)
        gap = np.empty(n)
        valid = np.empty(n, dtype=np.bool_)
        p, r = self.params, self.robot
        dt = p.sim_time / p.sim_steps
        dv, dw = r.acc_lim_x * dt, r.acc_lim_theta * dt
        i = evaluate(x0, y0, th0, V, W, VT, WT, dv, dw, dt, p.sim_steps, circles, blocked, dist,
                     local_map.tf, gx, gy, path, path_s, self.weights, self.reach, p.occ_range, moving,
                     False, check_all, cost, gap, valid)
        if i < 0 and len(moving) and v_cap is not None:
            # under the cap everything meets a moving obstacle that is really there: getting out of its way
            # comes before the obstacle that might come out of hiding, so the whole window is tried
            V, W, VT, WT, win = self._all_samples(v0, w0)
            cost, gap, valid = np.empty(len(V)), np.empty(len(V)), np.empty(len(V), dtype=np.bool_)
            i = evaluate(x0, y0, th0, V, W, VT, WT, dv, dw, dt, p.sim_steps, circles, blocked, dist,
                         local_map.tf, gx, gy, path, path_s, self.weights, self.reach, p.occ_range, moving,
                         False, check_all, cost, gap, valid)
        if i < 0 and len(moving):
            # everything meets a moving obstacle: stay out of its way as long as possible, backing off too
            v_back = max(r.escape_vel, v0 - r.acc_lim_x * p.control_period)
            V2, W2, VT2, WT2, _ = self._all_samples(v0, w0, v_min=v_back)
            cost2, gap2, valid2 = np.empty(len(V2)), np.empty(len(V2)), np.empty(len(V2), dtype=np.bool_)
            k = evaluate(x0, y0, th0, V2, W2, VT2, WT2, dv, dw, dt, p.sim_steps, circles, blocked, dist,
                         local_map.tf, gx, gy, path, path_s, self.weights, self.reach, p.occ_range, moving,
                         True, False, cost2, gap2, valid2)
            if k >= 0:
                return DWAResult(float(V2[k]), float(W2[k]), "evade", V2, W2, cost2, valid2, float(gap2[k]), win,
                                 False, VT2, WT2, int(k))
        if i < 0:
            v, w = self.brake(v0, w0)
            return DWAResult(v, w, "no_trajectory", V, W, cost, valid, 0.0, win, check_all, VT, WT, -1)
        return DWAResult(float(V[i]), float(W[i]), "ok", V, W, cost, valid, float(gap[i]), win, check_all, VT, WT,
                         int(i))

    def _all_samples(self, v0, w0, v_min=None, v_cap=None):
        """Window samples then ramp samples: (commands v, w, targets v, w, window)."""
        V, W, win = self.samples(v0, w0, v_min=v_min, v_cap=v_cap)
        RV, RW, RVT, RWT = self.ramp_samples(v0, w0, v_min=v_min, v_cap=v_cap)
        return (np.concatenate([V, RV]), np.concatenate([W, RW]), np.concatenate([V, RVT]),
                np.concatenate([W, RWT]), win)

    def times(self) -> np.ndarray:
        """(sim_steps,) the times (s ahead) of the roll-out's steps, where moving obstacles are predicted."""
        p = self.params
        return (np.arange(p.sim_steps) + 1) * (p.sim_time / p.sim_steps)

    def predicted(self, moving) -> np.ndarray:
        """``moving`` as (K, sim_steps, 6) capsules (see :meth:`compute`)."""
        p = self.params
        if moving is None:
            return np.zeros((0, p.sim_steps, 6))
        m = np.asarray(moving, dtype=float)
        if m.ndim == 3:
            if m.shape[1:] != (p.sim_steps, 6):
                raise ValueError(f"predicted moving obstacles must be (K, {p.sim_steps}, 6), got {m.shape}")
            return np.ascontiguousarray(m)
        m = m.reshape(-1, 5)
        t = self.times()
        out = np.empty((len(m), len(t), 6))
        for k, (x, y, vx, vy, r) in enumerate(m):
            speed = math.hypot(vx, vy)
            out[k, :, 0] = out[k, :, 2] = x + vx * t
            out[k, :, 1] = out[k, :, 3] = y + vy * t
            out[k, :, 4] = r + p.moving_uncertainty * speed * t
            out[k, :, 5] = speed
        return out

    def rollout(self, pose, v: float, w: float, vt: float | None = None, wt: float | None = None) -> np.ndarray:
        """(sim_steps + 1, 3) poses of the trajectory from ``pose`` that starts at (v, w) and accelerates
        towards (vt, wt) (constant without them), as the DWA rolls it out (for drawing)."""
        p, r = self.params, self.robot
        dt = p.sim_time / p.sim_steps
        vt = v if vt is None else vt
        wt = w if wt is None else wt
        out = [tuple(float(c) for c in pose)]
        for k in range(p.sim_steps):  # the same profile as the compiled roll-out, by the same function
            vk = float(_toward(float(v), float(vt), r.acc_lim_x * dt * k))
            wk = float(_toward(float(w), float(wt), r.acc_lim_theta * dt * k))
            out.append(self.robot.integrate(out[-1], vk, wk, dt))
        return np.array(out)
