"""Redundant-waypoint pruning (the paper's Sec. 3.2).

Walk the waypoints from the start; a waypoint is dropped when the last kept waypoint sees the one after it
(line of sight, :mod:`ibjps.path.los`). By the triangle inequality a dropped waypoint never lengthens the
path, and every kept segment is collision-free under the strict line-of-sight rule.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ibjps.path.los import los_padded, padded_passable


@njit(cache=True)
def prune_padded(pas, Wp, wps):
    """Pruned copy of the (K, 2) waypoint array ``wps`` on the padded grid ``pas``."""
    k = wps.shape[0]
    if k <= 2:
        return wps.copy()
    keep = np.zeros(k, dtype=np.bool_)
    keep[0] = True
    keep[k - 1] = True
    anchor = 0
    for i in range(1, k - 1):
        if not los_padded(pas, Wp, wps[anchor, 0], wps[anchor, 1], wps[i + 1, 0], wps[i + 1, 1]):
            keep[i] = True
            anchor = i
    return wps[keep].copy()


def prune_path(grid, waypoints) -> np.ndarray:
    """Pruned waypoints ((K, 2) int array of cells) on a GridMap."""
    wps = np.asarray(waypoints, dtype=np.int64).reshape(-1, 2)
    return prune_padded(padded_passable(grid.blocked), grid.width + 2, wps)
