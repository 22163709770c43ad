"""Path measures shared by every layer: length, arc length, turning points, dense cells."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ibjps.path.los import segment_cells


@njit(cache=True)
def length_and_turns(wps):
    """(Euclidean length, turning points) of a (K, 2) int64 waypoint array; see the two functions below."""
    k = wps.shape[0]
    length = 0.0
    turns = 0
    pdx = 0
    pdy = 0
    have_prev = False
    for i in range(1, k):
        dx = wps[i, 0] - wps[i - 1, 0]
        dy = wps[i, 1] - wps[i - 1, 1]
        if dx == 0 and dy == 0:
            continue
        length += math.sqrt(dx * dx + dy * dy)
        if have_prev and (pdx * dy - pdy * dx != 0 or pdx * dx + pdy * dy <= 0):
            turns += 1
        pdx = dx
        pdy = dy
        have_prev = True
    return length, turns


def path_length(waypoints) -> float:
    """Euclidean length along the (K, 2) waypoints, in their units (cells for cells, metres for world points)."""
    w = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    if len(w) < 2:
        return 0.0
    return float(np.hypot(*np.diff(w, axis=0).T).sum())


def arc_lengths(points) -> np.ndarray:
    """The length along the (K, 2) polyline ``points`` up to each of its points ((K,) floats, 0 first), in their
    units; the last is :func:`path_length`."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])


def turning_points(waypoints) -> int:
    """Interior waypoints where the direction of travel changes (collinear waypoints do not count); the
    rule of :func:`length_and_turns`."""
    w = np.ascontiguousarray(np.asarray(waypoints, dtype=np.int64).reshape(-1, 2))
    return int(length_and_turns(w)[1])


def dense_cells(waypoints) -> np.ndarray:
    """Every cell the path passes through, in order ((N, 2) int array); the segment rule is the one of
    :func:`ibjps.path.los.segment_cells`, so an 8-direction run gives its cells step by step."""
    w = np.asarray(waypoints, dtype=np.int64).reshape(-1, 2)
    if len(w) == 0:
        return np.empty((0, 2), dtype=np.int64)
    parts = [w[:1]]
    for a, b in zip(w[:-1], w[1:], strict=True):
        parts.append(segment_cells(int(a[0]), int(a[1]), int(b[0]), int(b[1]))[1:])
    return np.concatenate(parts)
