"""Path measures shared by every layer: length, turning points, dense cells."""

from __future__ import annotations

import numpy as np

from ibjps.path.los import segment_cells


def path_length(waypoints) -> float:
    """Euclidean length (cells) along the waypoints."""
    w = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    if len(w) < 2:
        return 0.0
    return float(np.hypot(*np.diff(w, axis=0).T).sum())


def turning_points(waypoints) -> int:
    """Interior waypoints where the direction of travel changes (collinear waypoints do not count)."""
    w = np.asarray(waypoints, dtype=np.int64).reshape(-1, 2)
    if len(w) < 3:
        return 0
    seg = np.diff(w, axis=0)
    seg = seg[np.any(seg != 0, axis=1)]
    if len(seg) < 2:
        return 0
    a, b = seg[:-1], seg[1:]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    dot = (a * b).sum(axis=1)
    return int(np.count_nonzero((cross != 0) | (dot <= 0)))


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
