"""An independent optimal-length oracle: scipy's Dijkstra on the 8-connected grid graph.

Written from the movement model's definition only (no ibjps search code), so that the planners are checked
against something that shares none of their logic.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra


def grid_graph(blocked: np.ndarray, corner_cutting: bool = False) -> csr_matrix:
    h, w = blocked.shape
    free = ~blocked
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, costs = [], [], []
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dx == 0 and dy == 0:
                continue
            ys, xs = np.nonzero(free)
            ny, nx = ys + dy, xs + dx
            ok = (ny >= 0) & (ny < h) & (nx >= 0) & (nx < w)
            ys, xs, ny, nx = ys[ok], xs[ok], ny[ok], nx[ok]
            ok = free[ny, nx]
            if dx != 0 and dy != 0:
                side_a = free[ys, nx]
                side_b = free[ny, xs]
                ok &= (side_a | side_b) if corner_cutting else (side_a & side_b)
            ys, xs, ny, nx = ys[ok], xs[ok], ny[ok], nx[ok]
            rows.append(idx[ys, xs])
            cols.append(idx[ny, nx])
            costs.append(np.full(len(ys), math.sqrt(2.0) if dx and dy else 1.0))
    return csr_matrix((np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w))


def optimal_lengths(blocked: np.ndarray, start, corner_cutting: bool = False) -> np.ndarray:
    """(H, W) array of optimal path lengths from ``start`` = (x, y); inf where unreachable."""
    h, w = blocked.shape
    dist = dijkstra(grid_graph(blocked, corner_cutting), indices=start[1] * w + start[0])
    return dist.reshape(h, w)
