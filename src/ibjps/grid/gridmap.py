"""The occupancy grid every other layer works on.

Conventions (defined here once, imported everywhere else):

* ``blocked`` is a ``(height, width)`` bool array, ``True`` = obstacle.
* A cell is addressed as ``(x, y)`` = (column, row), like MovingAI. Row 0 is the **top** row of the
  array / image / ``.map`` file, so ``blocked[y, x]`` is cell ``(x, y)``.
* World coordinates follow ROS ``map_server``: metres, x to the right, y **up**; ``origin`` is the world
  pose ``(x, y, yaw)`` of the lower-left corner of the map (the bottom-left corner of cell
  ``(0, height - 1)``), yaw counter-clockwise in radians. Because internal row 0 is the top row, the world
  y of a cell grows as its row index falls; the loaders and ``cell_to_world`` / ``world_to_cell`` do that
  flip, so a path planned on a YAML map comes back in correct world metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ibjps.errors import CellError

#: Refuse maps with more cells than this before allocating them (8192 x 8192). Loaders accept a
#: ``max_cells`` option to raise it deliberately.
MAX_CELLS = 8192 * 8192


@dataclass(frozen=True, eq=False)
class GridMap:
    """An occupancy grid with its metric placement.

    Parameters
    ----------
    blocked : (H, W) array-like of bool
        ``True`` where a cell is an obstacle. Copied and made read-only.
    resolution : float
        Metres per cell (> 0).
    origin : (x, y, yaw)
        World pose of the map's lower-left corner, as in ROS ``map_server``.
    name : str
        A label (file stem for loaded maps).
    unknown : (H, W) bool array, optional
        Cells that were "unknown" in the source (ROS trinary maps). They are already counted in
        ``blocked`` or not, according to the loader's ``unknown`` option; kept so writers can round-trip.
    """

    blocked: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    name: str = ""
    unknown: np.ndarray | None = field(default=None)

    def __post_init__(self):
        blocked = np.array(self.blocked, dtype=bool, copy=True)
        if blocked.ndim != 2 or blocked.shape[0] < 1 or blocked.shape[1] < 1:
            raise ValueError(f"a grid needs a non-empty 2-D array, got shape {blocked.shape}")
        if blocked.size > MAX_CELLS:
            raise ValueError(f"grid of {blocked.shape[1]}x{blocked.shape[0]} exceeds {MAX_CELLS} cells")
        blocked.setflags(write=False)
        object.__setattr__(self, "blocked", blocked)
        res = float(self.resolution)
        if not math.isfinite(res) or res <= 0:
            raise ValueError(
                f"resolution must be a positive number of metres per cell, got {self.resolution!r}")
        object.__setattr__(self, "resolution", res)
        origin = tuple(float(v) for v in self.origin)
        if len(origin) == 2:
            origin = (*origin, 0.0)
        if len(origin) != 3 or not all(math.isfinite(v) for v in origin):
            raise ValueError(f"origin must be three finite numbers (x, y, yaw), got {self.origin!r}")
        object.__setattr__(self, "origin", origin)
        if self.unknown is not None:
            unknown = np.array(self.unknown, dtype=bool, copy=True)
            if unknown.shape != blocked.shape:
                raise ValueError("unknown mask must have the same shape as the grid")
            unknown.setflags(write=False)
            object.__setattr__(self, "unknown", unknown if unknown.any() else None)

    # ----------------------------------------------------------------- size and occupancy
    @property
    def height(self) -> int:
        return int(self.blocked.shape[0])

    @property
    def width(self) -> int:
        return int(self.blocked.shape[1])

    @property
    def shape(self) -> tuple[int, int]:
        return self.height, self.width

    @property
    def n_cells(self) -> int:
        return int(self.blocked.size)

    @property
    def free(self) -> np.ndarray:
        """``~blocked`` (a new array)."""
        return ~self.blocked

    @property
    def free_share(self) -> float:
        return float(1.0 - self.blocked.mean())

    def in_bounds(self, x, y):
        """Whether cell(s) ``(x, y)`` lie on the map (scalars or arrays)."""
        x = np.asarray(x)
        y = np.asarray(y)
        ok = (x >= 0) & (x < self.width) & (y >= 0) & (y < self.height)
        return bool(ok) if ok.ndim == 0 else ok

    def is_free(self, x, y):
        """Whether cell(s) ``(x, y)`` are on the map and not blocked (scalars or arrays)."""
        x = np.asarray(x, dtype=np.int64)
        y = np.asarray(y, dtype=np.int64)
        inside = (x >= 0) & (x < self.width) & (y >= 0) & (y < self.height)
        out = np.zeros(np.broadcast(x, y).shape, dtype=bool)
        xi, yi = np.broadcast_arrays(x, y)
        out[inside] = ~self.blocked[yi[inside], xi[inside]]
        return bool(out) if out.ndim == 0 else out

    def check_cell(self, cell, what: str = "cell") -> tuple[int, int]:
        """Return ``cell`` as a pair of ints, or raise :class:`CellError` saying what is wrong with it."""
        try:
            x, y = cell
            if float(x) != int(x) or float(y) != int(y):
                raise TypeError
            x, y = int(x), int(y)
        except (TypeError, ValueError):
            raise CellError(
                f"{what} must be a pair of integer cell coordinates (x, y), got {cell!r}") from None
        if not (0 <= x < self.blocked.shape[1] and 0 <= y < self.blocked.shape[0]):
            raise CellError(
                f"{what} ({x}, {y}) is off the map "
                f"(x must be in 0..{self.width - 1}, y in 0..{self.height - 1})"
            )
        if self.blocked[y, x]:
            raise CellError(f"{what} ({x}, {y}) is inside an obstacle")
        return x, y

    # ----------------------------------------------------------------- world <-> cell
    def cell_to_world(self, x, y):
        """World coordinates (metres) of the centres of cell(s) ``(x, y)``; scalars or arrays."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        ox, oy, yaw = self.origin
        # map frame: u to the right, v up, measured from the lower-left corner
        u = (x + 0.5) * self.resolution
        v = (self.height - y - 0.5) * self.resolution
        c, s = math.cos(yaw), math.sin(yaw)
        wx = ox + c * u - s * v
        wy = oy + s * u + c * v
        if wx.ndim == 0:
            return float(wx), float(wy)
        return wx, wy

    def world_to_cell(self, wx, wy):
        """Cell(s) ``(x, y)`` containing world point(s) ``(wx, wy)``; may be off the map (check with
        :meth:`in_bounds`)."""
        wx = np.asarray(wx, dtype=float)
        wy = np.asarray(wy, dtype=float)
        ox, oy, yaw = self.origin
        c, s = math.cos(yaw), math.sin(yaw)
        du, dv = wx - ox, wy - oy
        u = c * du + s * dv
        v = -s * du + c * dv
        x = np.floor(u / self.resolution).astype(np.int64)
        y = (self.height - 1 - np.floor(v / self.resolution)).astype(np.int64)
        if x.ndim == 0:
            return int(x), int(y)
        return x, y

    def bounds_m(self) -> tuple[float, float, float, float]:
        """Axis-aligned bounding box ``(xmin, ymin, xmax, ymax)`` of the map in world metres."""
        ox, oy, yaw = self.origin
        w, h = self.width * self.resolution, self.height * self.resolution
        c, s = math.cos(yaw), math.sin(yaw)
        corners = [(ox + c * u - s * v, oy + s * u + c * v) for u, v in ((0, 0), (w, 0), (0, h), (w, h))]
        xs, ys = zip(*corners, strict=True)
        return min(xs), min(ys), max(xs), max(ys)

    # ----------------------------------------------------------------- derived maps
    def clearance(self, border_is_obstacle: bool = True) -> np.ndarray:
        """Distance in metres from each cell centre to the centre of the nearest blocked cell.

        0 on blocked cells. With ``border_is_obstacle`` (default) the ring of cells just outside the map
        counts as blocked, so a robot is kept away from the map edge as from a wall; without it, a map with
        no obstacle at all has infinite clearance everywhere.
        """
        from scipy import ndimage  # lazy: scipy.ndimage costs 0.2-0.4 s at import
        free = ~self.blocked
        if border_is_obstacle:
            padded = np.pad(free, 1, constant_values=False)
            dist = ndimage.distance_transform_edt(padded)[1:-1, 1:-1]
        else:
            if free.all():
                return np.full(self.shape, np.inf)
            dist = ndimage.distance_transform_edt(free)
        return dist * self.resolution

    def inflate(self, radius_m: float) -> GridMap:
        """A new map in which every cell whose centre lies within ``radius_m`` (inclusive) of the centre of
        a blocked cell is blocked too (the costmap "inscribed radius" rule). The map edge is not an
        obstacle here: inflation only grows real obstacles."""
        radius_m = float(radius_m)
        if not math.isfinite(radius_m) or radius_m < 0:
            raise ValueError(f"inflation radius must be a non-negative number of metres, got {radius_m!r}")
        if radius_m == 0 or not self.blocked.any():
            return self.replace()
        dist = self.clearance(border_is_obstacle=False)
        # a small tolerance so that radius 1.0 m on a 1 m grid does include the 4-neighbours
        blocked = dist <= radius_m + 1e-9 * self.resolution
        return self.replace(blocked=blocked, name=f"{self.name}+inflated{radius_m:g}m" if self.name else "")

    def replace(self, **changes) -> GridMap:
        """A copy with some fields changed (like ``dataclasses.replace``)."""
        fields = dict(blocked=self.blocked, resolution=self.resolution, origin=self.origin, name=self.name,
                      unknown=self.unknown)
        fields.update(changes)
        return GridMap(**fields)

    def connected_components(self) -> tuple[np.ndarray, int]:
        """Label the free cells by the region reachable from them: ``(labels, count)``, 0 on blocked cells.

        Under both movement models a legal diagonal move has at least one free cardinal cell beside it, and
        the two cardinal moves through that cell join the same endpoints, so the reachable regions are the
        4-connected components in both.
        """
        from scipy import ndimage  # lazy: scipy.ndimage costs 0.2-0.4 s at import
        labels, n = ndimage.label(~self.blocked)
        return labels, int(n)

    def __repr__(self) -> str:
        name = f" {self.name!r}" if self.name else ""
        return (f"GridMap{name}({self.width}x{self.height}, {self.resolution:g} m/cell, "
                f"origin={self.origin}, {100 * (1 - self.free_share):.1f}% blocked)")
