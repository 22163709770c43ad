"""Local-goal selection on the global path (a pure-pursuit-style carrot for the DWA).

The robot's progress along the dense path is tracked forwards only (the nearest path point in a window
ahead), so the local goal never falls back behind the robot. The local goal is the farthest path point
within ``lookahead`` metres ahead that the robot sees: the straight line to it keeps the robot's radius
from every obstacle. The Heading term of Eq. (8) aims at that visible point (one behind a wall would pull
the robot into the wall while the path goes round it); the Goal and Path terms use the path up to the
lookahead. Near the end the carrot is put a little beyond the goal (:meth:`PathFollower.past_goal`): aimed
at the goal itself, the DWA approaches it exponentially, each trajectory that ends on it being the best.
"""

from __future__ import annotations

import math

import numpy as np

from ibjps.local.costmap import LocalMap, segment_clearance
from ibjps.local.global_path import GlobalPath


class PathFollower:
    """Progress along one :class:`GlobalPath` and the local goal ahead of the robot."""

    def __init__(self, path: GlobalPath, lookahead_m: float, robot_radius_m: float):
        self.path = path
        self.lookahead_m = float(lookahead_m)
        self.robot_radius_m = float(robot_radius_m)
        #: index of the path point the robot has got to
        self.i = 0

    def track(self, x: float, y: float) -> int:
        """Move the progress index forward to the nearest path point within two lookaheads ahead."""
        pts, s = self.path.points, self.path.s
        end = int(np.searchsorted(s, s[self.i] + 2.0 * self.lookahead_m + 1.0)) + 1
        seg = pts[self.i:end]
        self.i = max(self.i, self.i + int(np.argmin(np.hypot(seg[:, 0] - x, seg[:, 1] - y))))
        return self.i

    def remaining(self, x: float, y: float) -> float:
        """Metres left along the path from the robot (through its progress point) to the goal."""
        p = self.path.points[self.i]
        return float(self.path.s[-1] - self.path.s[self.i]) + math.hypot(x - p[0], y - p[1])

    def ahead(self, distance_m: float) -> np.ndarray:
        """The path points from the robot's progress point up to ``distance_m`` further on."""
        s = self.path.s
        j = min(len(s) - 1, int(np.searchsorted(s, s[self.i] + distance_m)))
        return self.path.points[self.i:j + 1]

    def local_goal(self, local_map: LocalMap, x: float, y: float, margin: float = 0.0):
        """``(segment, goal, at_end)``: the path from the progress point to ``lookahead`` ahead (what the Goal
        and Path terms follow), the farthest point of it that the robot sees keeping its radius plus
        ``margin`` (the Heading term's target), and whether that point is the path's last."""
        pts, s = self.path.points, self.path.s
        j_max = min(len(s) - 1, int(np.searchsorted(s, s[self.i] + self.lookahead_m)))
        k = farthest_in_sight(local_map, (x, y), pts[self.i + 1:j_max + 1], self.robot_radius_m + margin)
        j = self.i + 1 + k if k >= 0 else min(self.i + 1, len(s) - 1)
        return pts[self.i:j_max + 1], (float(pts[j, 0]), float(pts[j, 1])), j == len(s) - 1

    def past_goal(self, local_map: LocalMap, x: float, y: float, goal_xy, tolerance_m: float,
                  margin: float = 0.0):
        """A carrot ``2 tolerance_m`` beyond the goal on the line from the robot through it, if the robot sees
        it (else half or a quarter of that distance, or None): the robot then enters the tolerance circle at a
        speed and brakes inside it, instead of creeping up to the goal."""
        gx, gy = goal_xy
        d = math.hypot(gx - x, gy - y)
        if d < 1e-9:
            return None
        reach = 2.0 * tolerance_m
        candidates = [(gx + (gx - x) / d * f * reach, gy + (gy - y) / d * f * reach) for f in (0.25, 0.5, 1.0)]
        k = farthest_in_sight(local_map, (x, y), candidates, self.robot_radius_m + margin)
        return candidates[k] if k >= 0 else None


def farthest_in_sight(local_map: LocalMap, a, points, keep_m: float) -> int:
    """Index of the last of ``points`` (world metres) that the straight line from ``a`` reaches keeping
    ``keep_m`` from every blocked cell of ``local_map``, or -1 if none."""
    if len(points) == 0:
        return -1
    blocked, _ = local_map.arrays()
    need = keep_m / local_map.grid.resolution
    g = local_map.to_grid(np.vstack([np.reshape(a, (1, 2)), np.reshape(points, (-1, 2))]))
    for k in range(len(g) - 1, 0, -1):
        if segment_clearance(blocked, g[0, 0], g[0, 1], g[k, 0], g[k, 1], need + 1e-6) >= need:
            return k - 1
    return -1
