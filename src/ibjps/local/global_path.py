"""The navigator's global path provider: the paper's planner (I-BJPS by default) on the known map plus the
sensed static obstacles, made fit for a robot with a radius, smoothed (Eq. 6) and joined to the robot.

:meth:`GlobalPathProvider.plan`, top to bottom:

1. the robot's cell (or the nearest free cell within two) and the goal's cell;
2. on a grid finer than the robot, the map is inflated by the robot's radius plus its safety margin (as
   move_base's global costmap is); where inflation closes the way (a doorway barely wider than the robot,
   the robot's own cell next to a wall) smaller inflations are tried, down to none;
3. the paper's redundant-waypoint pruning, with a line of sight that keeps the clearance the inflation gave
   (the strict rule lets a segment graze a corner), then Bezier smoothing where the curves keep it too;
4. the path starts at the robot itself, joined at the farthest of its first points that the robot reaches
   in a straight line keeping that clearance, and ends exactly at the goal; it is densified to half a cell.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ibjps.grid.gridmap import GridMap
from ibjps.local.costmap import SQRT1_2, LocalMap, prune_with_clearance, segment_clearance
from ibjps.local.params import DWAParams
from ibjps.local.robot import FourWheelDiffDrive
from ibjps.path.metrics import arc_lengths, dense_cells
from ibjps.path.smooth import smooth
from ibjps.planner import Planner
from ibjps.search.presets import resolve


@dataclass(frozen=True)
class GlobalPath:
    """A smoothed global path: ``points`` (N, 2) world metres, dense (spacing <= half a cell)."""

    points: np.ndarray
    #: (N,) arc length from the first point, metres.
    s: np.ndarray
    #: the planner's waypoints (cells) before smoothing.
    waypoints: np.ndarray
    #: time (s, the navigator's clock) the path was planned at.
    t: float

    @property
    def length_m(self) -> float:
        return float(self.s[-1])


def resample_polyline(points, spacing: float) -> np.ndarray:
    """The polyline ``points`` with extra points so that no two consecutive ones are farther apart than
    ``spacing`` (a sparse JPS path has waypoints tens of metres apart; a local goal needs finer steps)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        return pts.copy()
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(1, int(math.ceil(math.hypot(*(b - a)) / spacing)))
        t = np.arange(1, n + 1)[:, None] / n
        out.append(a + (b - a) * t)
    return np.concatenate(out)


def free_cell_near(grid: GridMap, x: float, y: float, blocked: np.ndarray, radius_cells: int = 2):
    """The free cell of ``blocked`` within ``radius_cells`` whose centre is nearest to the world point
    (x, y), or None."""
    cx, cy = grid.world_to_cell(x, y)
    best = None
    for dy in range(-radius_cells, radius_cells + 1):
        for dx in range(-radius_cells, radius_cells + 1):
            qx, qy = cx + dx, cy + dy
            if 0 <= qx < grid.width and 0 <= qy < grid.height and not blocked[qy, qx]:
                wx, wy = grid.cell_to_world(qx, qy)
                d = math.hypot(wx - x, wy - y)
                if best is None or d < best[0]:
                    best = (d, (qx, qy))
    return None if best is None else best[1]


def cells_to_world(grid: GridMap, cells: np.ndarray) -> np.ndarray:
    """(N, 2) world points of the centres of ``cells`` (N, 2) ``(x, y)``."""
    cells = np.asarray(cells).reshape(-1, 2)
    return np.stack(grid.cell_to_world(cells[:, 0], cells[:, 1]), axis=1).astype(float).reshape(-1, 2)


class GlobalPathProvider:
    """Plans :class:`GlobalPath` s for one robot on one map (see the module doc)."""

    def __init__(self, grid: GridMap, robot: FourWheelDiffDrive, params: DWAParams):
        self.grid = grid
        self.robot = robot
        self.params = params

    @property
    def radius(self) -> float:
        """The robot's radius plus its safety margin, metres: what a path keeps from obstacles if it can."""
        return self.robot.outer_radius_m + self.params.safety_margin

    def exists(self, blocked: np.ndarray, pose, goal_xy) -> bool:
        """The robot's cell and the goal's are connected on ``blocked`` (4-connected components: a diagonal
        move that cuts no corner needs both cardinal cells beside it free, so they are the planner's)."""
        start = free_cell_near(self.grid, pose[0], pose[1], blocked)
        goal = self.grid.world_to_cell(*goal_xy)
        if start is None or blocked[goal[1], goal[0]]:
            return False
        labels, _ = ndimage.label(~blocked)
        return bool(labels[start[1], start[0]] == labels[goal[1], goal[0]])

    def plan(self, blocked: np.ndarray, pose, goal_xy, t: float) -> GlobalPath | str:
        """A path from the robot at ``pose`` to ``goal_xy`` (world metres) avoiding ``blocked`` (H, W), or
        the reason (a str) why there is none."""
        grid = self.grid.replace(blocked=blocked)
        start = free_cell_near(self.grid, pose[0], pose[1], blocked)
        goal = self.grid.world_to_cell(*goal_xy)
        if start is None:
            return "the robot is surrounded by obstacles"
        if blocked[goal[1], goal[0]]:
            return "an obstacle covers the goal"
        algorithm = self.params.global_planner
        res_m = self.grid.resolution
        radius = self.radius
        res = None
        inflation = 0.0
        for inflation in (radius + res_m * SQRT1_2, radius, 0.0):
            if 0.0 < inflation <= 0.5 * res_m:
                continue  # inflating by less than half a cell blocks nothing on this grid
            plan_grid = grid.inflate(inflation) if inflation > 0 else grid
            pb = plan_grid.blocked
            if pb[start[1], start[0]] or pb[goal[1], goal[0]]:
                continue
            res = Planner(plan_grid).plan(start, goal, algorithm, prune=False)
            if res.found:
                break
        if res is None or not res.found:
            sensed = int(np.count_nonzero(blocked & ~self.grid.blocked))
            return f"no path on the map with {sensed} sensed obstacle cells"
        # the clearance the inflation guarantees the cell centres (a path through centres keeps half a cell)
        clearance = min(radius, max(0.5 * res_m, inflation - res_m * SQRT1_2))
        waypoints = np.asarray(res.waypoints, dtype=np.int64)
        if resolve(algorithm).prune:
            waypoints = prune_with_clearance(blocked, dense_cells(waypoints).astype(np.int64), clearance / res_m)
        pts = cells_to_world(self.grid, waypoints)
        try:
            sp = smooth(waypoints, grid)
            if np.all(LocalMap(grid).clearance(sp.points, cap_m=radius + 1.0) >= clearance - 1e-9):
                pts = sp.points
        except ValueError:  # a degenerate path: follow the waypoints themselves
            pass
        pts = resample_polyline(np.concatenate([pts, [list(goal_xy)]]), res_m / 2)
        pts = self._join(blocked, pose, pts, clearance)
        s = arc_lengths(pts)
        return GlobalPath(pts, s, waypoints, float(t))

    def _join(self, blocked: np.ndarray, pose, pts: np.ndarray, clearance: float) -> np.ndarray:
        """``pts`` begun at the robot. The path starts at the centre of the robot's cell, which may lie
        behind or beside the robot: join it at the farthest of its first points (two cells' worth) that the
        robot reaches in a straight line keeping ``clearance``, or the Goal and Path terms would pull the
        robot back to that centre first."""
        lm = LocalMap(self.grid)
        here = np.array([float(pose[0]), float(pose[1])])
        g_here = lm.to_grid([here])[0]
        g_head = lm.to_grid(pts[:min(len(pts), 5)])
        need = clearance / self.grid.resolution
        k = 0
        for m in range(len(g_head) - 1, 0, -1):
            if segment_clearance(blocked, g_here[0], g_here[1], g_head[m, 0], g_head[m, 1], need + 1e-6) >= need:
                k = m
                break
        return resample_polyline(np.concatenate([[here], pts[k:]]), self.grid.resolution / 2)
