"""nav_msgs/OccupancyGrid <-> :class:`~ibjps.GridMap`, without importing ROS.

An OccupancyGrid is ``info.width`` x ``info.height`` cells of ``info.resolution`` metres, placed by
``info.origin`` (the pose of the corner of cell (0, 0) -- the map's lower-left corner -- position x, y and a
quaternion of which only the yaw is used), and ``data``: int8 per cell, row-major, **ROS row 0 is the
bottom row** (world y grows with the row index), ``-1`` unknown, ``0..100`` occupancy in percent.
A :class:`GridMap` keeps row 0 at the top, so rows are reversed in both directions; the origin and the
resolution carry over unchanged (both follow map_server), so a cell centre has the same world coordinates
on either side.

Cell rule (the one map_server applies to a ``raw`` map image, :func:`ibjps.grid.formats.rosmap.classify`):
with ``p = value / 100``, ``p >= occupied_thresh`` is occupied, ``p < free_thresh`` is free, everything
else -- the values in between, ``-1``, and any value outside ``0..100`` -- is unknown. With map_server's
defaults (0.65 / 0.196): **0..19 free, 65..100 occupied, 20..64 and -1 unknown**. Unknown cells are
blocked unless ``unknown="free"``; ``GridMap.unknown`` keeps them either way.

Messages are read duck-typed (anything with ``.info.width`` ... and ``.data``: rospy messages, rosbags
messages, plain namespaces), so this module works without a ROS install.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ibjps.grid.formats import common
from ibjps.grid.formats.rosmap import DEFAULTS, classify
from ibjps.grid.gridmap import MAX_CELLS, GridMap

__all__ = [
    "FREE_VALUE",
    "OCCUPIED_VALUE",
    "UNKNOWN_VALUE",
    "OccupancyFields",
    "float32_decimal",
    "grid_from_msg",
    "grid_from_occupancy",
    "occupancy_from_grid",
    "quaternion_from_yaw",
    "to_msg",
    "yaw_from_quaternion",
]

#: Values written by :func:`occupancy_from_grid` (as map_server publishes a trinary map).
OCCUPIED_VALUE, FREE_VALUE, UNKNOWN_VALUE = 100, 0, -1


@dataclass(frozen=True, eq=False)
class OccupancyFields:
    """The fields of an OccupancyGrid: ``data`` is (width * height,) int8, ROS row order (row 0 at the
    bottom); ``origin`` is ``(x, y, yaw)`` of the lower-left corner."""

    width: int
    height: int
    resolution: float
    origin: tuple[float, float, float]
    data: np.ndarray


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """The yaw (rotation about z, radians) of a quaternion (of any length). The all-zero quaternion -- what an unset
    ``geometry_msgs/Quaternion`` holds -- is read as no rotation. Raises ``ValueError`` for non-finite
    values."""
    q = [float(x), float(y), float(z), float(w)]
    if not all(math.isfinite(v) for v in q):
        raise ValueError(f"orientation quaternion must be finite, got {tuple(q)}")
    if not any(q):
        return 0.0
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)  # any scale: not normalised first


def quaternion_from_yaw(yaw: float) -> tuple[float, float, float, float]:
    """``(x, y, z, w)`` of a rotation by ``yaw`` radians about z."""
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def _data_array(data) -> np.ndarray:
    """``data`` as a flat int16 array. rospy gives int8[] as a tuple of ints; ``bytes`` (as some
    serialisers give it) are reinterpreted as int8."""
    if isinstance(data, bytes | bytearray | memoryview):
        arr = np.frombuffer(bytes(data), dtype=np.int8)
    else:
        arr = np.asarray(data)
        if arr.dtype == object or arr.dtype.kind not in "iub":
            raise ValueError(f"OccupancyGrid data must be integers, got {arr.dtype} values")
    return arr.reshape(-1).astype(np.int16)


def grid_from_occupancy(width, height, resolution, origin, data, *, occupied_thresh: float | None = None,
                        free_thresh: float | None = None, unknown: str = "blocked", name: str = "",
                        max_cells: int | None = None) -> GridMap:
    """A :class:`GridMap` from OccupancyGrid fields (see the module docstring for the rules).

    ``origin`` is ``(x, y, yaw)``. Raises ``ValueError`` naming the problem for a zero or negative size,
    ``len(data) != width * height``, bad thresholds, a bad resolution or origin, or more than
    ``max_cells`` cells (checked before anything that size is allocated).
    """
    unknown = common.unknown_option(unknown)
    occ_th = DEFAULTS["occupied_thresh"] if occupied_thresh is None else float(occupied_thresh)
    free_th = DEFAULTS["free_thresh"] if free_thresh is None else float(free_thresh)
    if not (0.0 <= free_th < occ_th <= 1.0):
        raise ValueError(f"thresholds must satisfy 0 <= free_thresh < occupied_thresh <= 1, got "
                         f"free_thresh={free_th!r}, occupied_thresh={occ_th!r}")
    try:
        w, h = int(width), int(height)
    except (TypeError, ValueError):
        raise ValueError(f"OccupancyGrid width and height must be integers, got {width!r} x {height!r}") from None
    if w < 1 or h < 1:
        raise ValueError(f"OccupancyGrid is empty: width {w} x height {h}")
    limit = min(common.max_cells_option(max_cells), MAX_CELLS)
    if w * h > limit:
        raise ValueError(f"OccupancyGrid of {w} x {h} cells exceeds the limit of {limit} cells")
    values = _data_array(data)
    if values.size != w * h:
        raise ValueError(f"OccupancyGrid data has {values.size} values but width x height = {w} x {h} = "
                         f"{w * h}")
    rows = values.reshape(h, w)[::-1]  # ROS row 0 is the bottom row; ours is the top
    # classify's raw rule reads 0..255 "pixels" as percent; -1 (and every value outside 0..100) -> unknown
    pixels = np.where((rows >= 0) & (rows <= 100), rows, 255)
    occupied, free = classify(pixels, False, negate=False, occupied_thresh=occ_th, free_thresh=free_th,
                              mode="raw")
    unknown_mask = ~(occupied | free)
    blocked = occupied | (unknown_mask if unknown == "blocked" else False)
    return GridMap(blocked, resolution=resolution, origin=tuple(origin), name=name, unknown=unknown_mask)


def float32_decimal(value: float) -> float:
    """The shortest decimal that rounds to the same float32 as ``value``, as a float: ``info.resolution`` is a
    float32 on the wire, so a map saved with 0.05 m/cell arrives as 0.0500000007; reading it back as 0.05
    keeps world coordinates equal to those of the map_server YAML (and of the map that was published)."""
    return float(str(np.float32(value)))


def grid_from_msg(msg, **options) -> GridMap:
    """A :class:`GridMap` from an OccupancyGrid message (rospy, rosbags, or anything shaped like one).
    ``options`` as :func:`grid_from_occupancy`; raises ``ValueError`` for a malformed message.
    ``info.resolution`` (a float32) is read with :func:`float32_decimal`."""
    try:
        info = msg.info
        pose = info.origin
        pos, q = pose.position, pose.orientation
        ox, oy = float(pos.x), float(pos.y)
        yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)
        width, height, resolution, data = info.width, info.height, info.resolution, msg.data
    except AttributeError as exc:
        raise ValueError(f"not an OccupancyGrid message: {exc}") from None
    res = float(resolution)
    if math.isfinite(res):
        res = float32_decimal(res)
    if not (math.isfinite(res) and res > 0):
        raise ValueError(f"OccupancyGrid resolution must be a positive number of metres per cell, got {res!r}")
    if not (math.isfinite(ox) and math.isfinite(oy)):
        raise ValueError(f"OccupancyGrid origin must be finite, got ({ox!r}, {oy!r})")
    return grid_from_occupancy(width, height, res, (ox, oy, yaw), data, **options)


def occupancy_from_grid(grid: GridMap) -> OccupancyFields:
    """The OccupancyGrid fields of ``grid``: blocked 100, free 0, ``grid.unknown`` -1, rows in ROS order."""
    values = np.where(grid.blocked, OCCUPIED_VALUE, FREE_VALUE).astype(np.int8)
    if grid.unknown is not None:
        values[grid.unknown] = UNKNOWN_VALUE
    data = np.ascontiguousarray(values[::-1]).reshape(-1)
    data.setflags(write=False)
    return OccupancyFields(grid.width, grid.height, grid.resolution, grid.origin, data)


def to_msg(grid: GridMap, msg, frame_id: str | None = None):
    """Fill an OccupancyGrid message instance ``msg`` (e.g. ``nav_msgs.msg.OccupancyGrid()``) from ``grid``
    and return it. ``data`` is set as a plain list of ints (rospy's serialiser wants a sequence)."""
    f = occupancy_from_grid(grid)
    if frame_id is not None:
        msg.header.frame_id = frame_id
    info = msg.info
    info.width, info.height, info.resolution = f.width, f.height, f.resolution
    info.origin.position.x, info.origin.position.y = f.origin[0], f.origin[1]
    info.origin.position.z = 0.0
    q = info.origin.orientation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(f.origin[2])
    msg.data = f.data.tolist()
    return msg
