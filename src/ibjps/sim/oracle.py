"""Could *any* robot have reached the goal? An omniscient, optimistic bound for a scenario.

A scenario with obstacles shuttling across narrow passages may leave no way through in time, and then no
local planner can succeed: a success rate only means something beside how many scenarios could be solved
at all. This module answers that from above: the earliest time at which a disc robot of the given radius
*that knows every obstacle's whole future* and moves holonomically at up to ``v_max`` (no acceleration
limit, no turning, no sensing) could be within the goal tolerance. If even that robot cannot make it within
the time limit, the scenario cannot be solved; if it can, a real robot still may not.

The computation is a reachability sweep in space-time, top to bottom:

1. A grid of sample points over the map, spaced ``cell = v_max * dt``, so one step of ``dt`` moves at most
   one cell (8 neighbours: diagonal steps are a little faster than ``v_max``, which only makes the bound
   more optimistic).
2. Every point is judged with the robot *shrunk* by half a sample cell's diagonal: a point counts as free
   when a robot standing anywhere in its cell might be, so the sampling never rules out a real way.
3. ``reach(0)`` is the start's cell; ``reach(t + dt)`` = ``reach(t)`` grown by one cell (waiting included),
   minus the points the static map or a moving obstacle (at its true position at ``t + dt``, square or
   disc) rules out. Obstacles are tested at the steps only, which is optimistic as well.
4. Moving obstacles are taken from a fresh copy of the world (:meth:`~ibjps.sim.world.World.fresh`) rolled
   on *without a robot*. For shuttling squares and waypoint agents that is their true motion; reactive
   agents (which avoid the robot) would move differently with a robot among them, so for them the answer
   is an approximation, not a bound.
5. The answer is the first ``t`` whose reachable set touches the goal (within ``xy_goal_tolerance`` plus
   half a cell diagonal), or None when that never happens before ``max_time_s`` (or the set dies out).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["earliest_arrival"]


def earliest_arrival(world, start_xy, goal_xy, *, radius_m: float, v_max: float, max_time_s: float,
                     goal_tolerance_m: float = 0.3, dt: float = 0.1) -> float | None:
    """The earliest time (s) at which an omniscient holonomic disc robot (see the module doc) starting at
    ``start_xy`` could be within ``goal_tolerance_m`` of ``goal_xy`` in ``world`` (a
    :class:`~ibjps.sim.world.World`), or None if not within ``max_time_s``."""
    from scipy import ndimage

    if not (v_max > 0 and dt > 0 and radius_m >= 0 and max_time_s >= 0):
        raise ValueError("earliest_arrival needs v_max > 0, dt > 0, radius_m >= 0 and max_time_s >= 0")
    grid = world.known
    cell = v_max * dt
    slack = cell * math.sqrt(0.5)  # half a sample cell's diagonal
    r_eff = max(radius_m - slack, 0.0)
    # sample points over the map's extent, in map-grid units (the map may be rotated in the world)
    nx = max(1, int(math.ceil(grid.width * grid.resolution / cell)))
    ny = max(1, int(math.ceil(grid.height * grid.resolution / cell)))
    step = cell / grid.resolution
    gx = (np.arange(nx) + 0.5) * step - 0.5
    gy = (np.arange(ny) + 0.5) * step - 0.5
    GX, GY = np.meshgrid(gx, gy)
    wx, wy = grid.cell_to_world(GX, GY)
    pts = np.stack([wx.ravel(), wy.ravel()], axis=1)
    static_free = (world.truth.clearance(pts, cap_m=r_eff + 1.0) >= r_eff).reshape(ny, nx)

    def distance_from(xy):
        return np.hypot(wx - xy[0], wy - xy[1])

    motion = world.fresh()  # never disturb the caller's world: rolling agents on changes its state
    shapes = [(ob.shape, ob.size_m) for ob in world.moving]
    d_start = distance_from(start_xy)
    reach = np.zeros((ny, nx), dtype=bool)
    reach[np.unravel_index(np.argmin(d_start), d_start.shape)] = True
    goal_zone = distance_from(goal_xy) <= goal_tolerance_m + slack
    if (reach & goal_zone).any():
        return 0.0
    structure = np.ones((3, 3), dtype=bool)
    n_steps = int(math.floor(max_time_s / dt + 1e-9))
    for k in range(1, n_steps + 1):
        t = k * dt
        grown = ndimage.binary_dilation(reach, structure=structure)
        free = static_free.copy()
        where = motion.positions(t)
        centres = world.truth.to_grid(where) if len(where) else where
        for (shape, size), (mx, my), (cu, cv) in zip(shapes, where, centres, strict=True):
            # only the sample points within reach of the obstacle (a window of the grid: rotation keeps
            # distances, so a window in grid axes holds every point near enough in the world)
            k = int(math.ceil((size * math.sqrt(2) + r_eff) / cell)) + 2
            i0, j0 = int(round((cu + 0.5) / step - 0.5)), int(round((cv + 0.5) / step - 0.5))
            rows, cols = slice(max(j0 - k, 0), max(j0 + k + 1, 0)), slice(max(i0 - k, 0), max(i0 + k + 1, 0))
            px, py = wx[rows, cols], wy[rows, cols]
            if shape == "disc":
                free[rows, cols] &= np.hypot(px - mx, py - my) - size >= r_eff
            else:
                dx = np.maximum(np.abs(px - mx) - size, 0.0)
                dy = np.maximum(np.abs(py - my) - size, 0.0)
                free[rows, cols] &= np.hypot(dx, dy) >= r_eff
        reach = grown & free
        if not reach.any():
            return None
        if (reach & goal_zone).any():
            return round(t, 6)
    return None
