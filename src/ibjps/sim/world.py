"""The simulated world: the true map (the known one plus obstacles the robot was not told about), moving
obstacles, a 2D laser, and the collision test that judges a run.

Moving obstacles are axis-aligned squares that shuttle between two points A and B at a constant speed
(the paper's yellow squares of Fig. 12b). Unknown static obstacles are blocked cells.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ibjps.grid.gridmap import GridMap
from ibjps.local.costmap import LocalMap, dda_start, dda_step


@dataclass(frozen=True)
class MovingObstacle:
    """A square of half side ``half_size_m`` moving A -> B -> A ... at ``speed_mps``, starting at A at time
    ``-phase_s`` (so at t = 0 it has already travelled ``phase_s * speed``)."""

    a: tuple[float, float]
    b: tuple[float, float]
    speed_mps: float
    half_size_m: float = 0.3
    phase_s: float = 0.0

    def position(self, t: float) -> tuple[float, float]:
        ax, ay = self.a
        bx, by = self.b
        L = math.hypot(bx - ax, by - ay)
        if L == 0 or self.speed_mps == 0:
            return ax, ay
        d = ((t + self.phase_s) * self.speed_mps) % (2 * L)
        f = d / L if d <= L else 2 - d / L
        return ax + f * (bx - ax), ay + f * (by - ay)

    def velocity(self, t: float) -> tuple[float, float]:
        ax, ay = self.a
        bx, by = self.b
        L = math.hypot(bx - ax, by - ay)
        if L == 0 or self.speed_mps == 0:
            return 0.0, 0.0
        d = ((t + self.phase_s) * self.speed_mps) % (2 * L)
        sign = 1.0 if d <= L else -1.0
        return sign * self.speed_mps * (bx - ax) / L, sign * self.speed_mps * (by - ay) / L


@dataclass(frozen=True)
class Laser:
    """A planar laser at the robot's centre: ``beams`` rays over 360 degrees up to ``range_m``."""

    beams: int = 180
    range_m: float = 8.0

    def __post_init__(self):
        if int(self.beams) != self.beams or self.beams < 1:
            raise ValueError(f"laser beams must be a positive integer, got {self.beams!r}")
        if not (math.isfinite(self.range_m) and self.range_m > 0):
            raise ValueError(f"laser range must be a positive number of metres, got {self.range_m!r}")


@njit(cache=True)
def _cast_static(blocked, gx0, gy0, dirx, diry, max_cells, out, hit_cell):
    """Distance (cells) along each unit direction from (gx0, gy0) to the first blocked cell square or the map
    edge, at most ``max_cells``; ``hit_cell[i]`` = (x, y) of the cell the beam stopped in (which may be off
    the map)."""
    H, W = blocked.shape
    for i in range(dirx.shape[0]):
        dx, dy = dirx[i], diry[i]
        ix, iy, sx, sy, tdx, tdy, tx, ty = dda_start(gx0, gy0, dx, dy)
        t = 0.0
        while True:
            if ix < 0 or iy < 0 or ix >= W or iy >= H or blocked[iy, ix]:
                break
            t = min(tx, ty)  # the border the step crosses
            ix, iy, tx, ty = dda_step(ix, iy, sx, sy, tdx, tdy, tx, ty)
            if t >= max_cells:
                t = max_cells
                break
        out[i] = min(t, max_cells)
        hit_cell[i, 0] = ix
        hit_cell[i, 1] = iy


@dataclass
class World:
    """The truth a simulated robot drives in. ``known`` is the map the robot is given; ``unknown_cells``
    (K, 2) cells (x, y) are blocked in reality only; ``moving`` are the moving obstacles."""

    known: GridMap
    unknown_cells: np.ndarray = field(default_factory=lambda: np.empty((0, 2), dtype=np.int64))
    moving: tuple[MovingObstacle, ...] = ()
    laser: Laser = field(default_factory=Laser)

    def __post_init__(self):
        cells = np.asarray(self.unknown_cells, dtype=np.int64).reshape(-1, 2)
        self.unknown_cells = cells
        true = self.known.blocked.copy()
        if len(cells):
            if not np.all(self.known.in_bounds(cells[:, 0], cells[:, 1])):
                raise ValueError("an unknown obstacle cell is off the map")
            true[cells[:, 1], cells[:, 0]] = True
        self.truth = LocalMap(self.known.replace(blocked=true))
        self.moving = tuple(self.moving)

    # ------------------------------------------------------------------ sensing
    def scan(self, pose, t: float):
        """One laser scan from ``pose`` at time ``t``: ``(origin_xy, end_xy (N, 2), hit (N,))``, world metres."""
        x, y, yaw = pose
        n, rmax = self.laser.beams, self.laser.range_m
        ang = yaw + np.arange(n) * (2 * math.pi / n)
        c, s = np.cos(ang), np.sin(ang)
        # static cells: march in grid units (row axis points down, hence -sin after the map's rotation)
        tf = self.truth.tf
        gdx = c * tf[2] + s * tf[3]
        gdy = -(-c * tf[3] + s * tf[2])
        g0 = self.truth.to_grid([[x, y]])[0]
        res = self.known.resolution
        dist = np.empty(n)
        cell = np.empty((n, 2), dtype=np.int64)
        _cast_static(self.truth.blocked, float(g0[0]), float(g0[1]), gdx, gdy, rmax / res, dist, cell)
        dist *= res
        # where each beam ends, and the centre of what it hit: the reported point is moved 1 mm towards
        # that centre, so it lies inside the obstacle's cell even for a grazing beam
        centre = np.stack(self.known.cell_to_world(cell[:, 0], cell[:, 1]), axis=1)
        # moving squares: slab test per beam
        for ob in self.moving:
            ox, oy = ob.position(t)
            h = ob.half_size_m
            with np.errstate(divide="ignore", invalid="ignore"):
                t1x, t2x = (ox - h - x) / c, (ox + h - x) / c
                t1y, t2y = (oy - h - y) / s, (oy + h - y) / s
            tmin = np.maximum(np.minimum(t1x, t2x), np.minimum(t1y, t2y))
            tmax = np.minimum(np.maximum(t1x, t2x), np.maximum(t1y, t2y))
            # (a beam parallel to a side divides by 0: +-inf give the right answer; 0/0 = NaN is no hit)
            hitm = (tmax >= np.maximum(tmin, 0)) & np.isfinite(tmin)
            dm = np.where(hitm, np.maximum(tmin, 0.0), np.inf)
            nearer = dm < dist
            dist = np.where(nearer, dm, dist)
            centre[nearer] = (ox, oy)
        hit = dist < rmax - 1e-9
        end = np.stack([x + c * dist, y + s * dist], axis=1)
        toward = centre - end
        norm = np.hypot(toward[:, 0], toward[:, 1])
        norm[norm == 0] = 1.0
        end = np.where(hit[:, None], end + 1e-3 * toward / norm[:, None], end)
        return np.array([[x, y]]), end, hit

    # ------------------------------------------------------------------ judging
    def clearance(self, pose, circles, t: float) -> tuple[float, str]:
        """The smallest gap (metres, < 0 = overlap) between the robot's circles and any obstacle, and what
        it is ("static" for the map and the unknown cells, "moving" for a moving obstacle)."""
        x, y, yaw = pose
        c, s = math.cos(yaw), math.sin(yaw)
        pts = np.array([[x + c * ox - s * oy, y + s * ox + c * oy] for ox, oy, _ in circles])
        rads = np.asarray(circles)[:, 2]
        gap_static = float(np.min(self.truth.clearance(pts, cap_m=50.0) - rads))
        best, kind = gap_static, "static"
        for ob in self.moving:
            mx, my = ob.position(t)
            h = ob.half_size_m
            dx = np.maximum(np.abs(pts[:, 0] - mx) - h, 0.0)
            dy = np.maximum(np.abs(pts[:, 1] - my) - h, 0.0)
            inside = (np.abs(pts[:, 0] - mx) <= h) & (np.abs(pts[:, 1] - my) <= h)
            g = np.where(inside, -1.0, np.hypot(dx, dy)) - rads
            if float(np.min(g)) < best:
                best, kind = float(np.min(g)), "moving"
        return best, kind

    def nearest_moving(self, pose, t: float):
        """The moving obstacle nearest to the robot's centre and its distance (None without any)."""
        if not self.moving:
            return None, math.inf
        d = [math.hypot(pose[0] - ob.position(t)[0], pose[1] - ob.position(t)[1]) for ob in self.moving]
        k = int(np.argmin(d))
        return self.moving[k], d[k]
