"""Wait or go round: one time-aware decision when moving obstacles hold the robot up.

The DWA already yields to moving obstacles step by step (it scores every trajectory against their predicted
positions at the same time), so a robot in front of a pedestrian crossing its path stops and lets it pass
without a rule. What the DWA's short horizon cannot tell is whether waiting will ever pay: a person standing
in a doorway, or a stream of them in a corridor, may hold the robot for a long time while a way round
exists. That is decided here, by comparing the expected time to the goal both ways:

* **waiting**: the *path-velocity decomposition* of Kant and Zucker (1986). The robot keeps its path and only
  chooses when to drive along it. For each start time ``t0`` on a grid over ``wait_horizon_s``, the robot
  is assumed to set off at ``t0`` and run the path ahead (``reach`` metres) at ``max_vel_x``; the earliest
  ``t0`` for which no predicted obstacle (constant velocity, mean position, its radius plus the robot's and
  the safety margin) is on the path where and when the robot is there is the wait. None found: waiting
  does not pay within the horizon (the obstacle stands, or keeps coming along the path).
* **going round**: a global plan on the map with the moving obstacles' discs swept over
  ``detour_horizon_s`` of their predicted motion blocked; its length over ``max_vel_x``.

The robot goes round when that is quicker than ``wait + remaining / max_vel_x``; otherwise it keeps its path
and the DWA waits. The assumptions are stated where they are made: constant velocity over the horizons,
the robot at full speed on either way (the same for both, so it favours neither), obstacles that do not
react to the robot (a reactive one only makes waiting shorter than predicted).
"""

from __future__ import annotations

import math

import numpy as np

from ibjps.local.costmap import LocalMap, disc_windows
from ibjps.path.metrics import arc_lengths


def wait_time(path_ahead: np.ndarray, predicted: np.ndarray, times: np.ndarray, keep_m: float,
              speed: float) -> float:
    """The earliest start time (s, one of ``times`` or 0) at which the robot, running ``path_ahead`` (M, 2)
    at ``speed`` from its first point, meets no predicted obstacle and is through before the last of
    ``times``; ``math.inf`` when there is none.

    ``predicted`` (K, S, 6) are the obstacles at ``times`` (S,) in the DWA's format (a, b, radius, speed; the
    mean position is the segment's middle); ``keep_m`` is the robot's radius plus its margin."""
    pts = np.asarray(path_ahead, dtype=float).reshape(-1, 2)
    if len(predicted) == 0 or len(pts) == 0:
        return 0.0
    s = arc_lengths(pts)
    centre = 0.5 * (predicted[:, :, 0:2] + predicted[:, :, 2:4])  # (K, S, 2)
    radius = predicted[:, :, 4] + keep_m
    t_all = np.concatenate([[0.0], np.asarray(times, dtype=float)])
    dt = float(times[1] - times[0]) if len(times) > 1 else float(times[0])
    run = s[-1] / max(speed, 1e-6)
    for t0 in t_all:
        if t0 + run > times[-1] + 1e-9:
            break  # the robot would still be on the way past the horizon, where nothing is known
        tj = t0 + s / max(speed, 1e-6)  # when the robot is at each path point
        k = np.clip(np.rint(tj / dt).astype(np.int64) - 1, 0, len(times) - 1)
        d = np.hypot(pts[None, :, 0] - centre[:, k, 0], pts[None, :, 1] - centre[:, k, 1])  # (K, M)
        if not np.any(d < radius[:, k]):
            return float(t0)
    return math.inf


def swept_cells(grid, predicted: np.ndarray, extra_m: float = 0.0) -> np.ndarray:
    """(H, W) bool: the cells whose squares come within each obstacle's predicted radius (plus ``extra_m``)
    of its predicted positions, at any of the predicted times."""
    lm = LocalMap(grid)
    mask = np.zeros(grid.shape, dtype=bool)
    if len(predicted) == 0:
        return mask
    centre = 0.5 * (predicted[:, :, 0:2] + predicted[:, :, 2:4]).reshape(-1, 2)
    radius = predicted[:, :, 4].reshape(-1) + extra_m
    for rows, cols, dist, rk in disc_windows(mask.shape, lm.to_grid(centre), radius / grid.resolution):
        mask[rows, cols] |= dist < rk
    return mask


def go_round(wait_s: float, remaining_m: float, detour_m: float | None, speed: float) -> bool:
    """Whether the way round (``detour_m`` long, None = there is none) is quicker than waiting ``wait_s`` and
    then driving the ``remaining_m`` of the current path, both at ``speed``."""
    if detour_m is None or not math.isfinite(detour_m):
        return False
    return detour_m / speed < wait_s + remaining_m / speed
