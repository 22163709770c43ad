"""Heuristics (the paper's Eqs. 2-4 plus octile) and the weights applied to them (constant, or Eq. 5).

Distances are in cells. On the 8-connected grid with costs 1 and sqrt(2):

* ``octile``    max + (sqrt2 - 1) min  -- the exact cost on an empty grid: admissible and consistent.
* ``euclidean`` Eq. (3)                -- admissible and consistent, weaker than octile.
* ``chebyshev`` Eq. (4)                -- admissible and consistent, weaker still.
* ``manhattan`` Eq. (2)                -- NOT admissible here (a diagonal step costs sqrt2 < 2): paths found
  with it are not guaranteed optimal.

Weights turn ``h`` into ``h*``:

* constant ``w``: ``h* = w h`` (``w = 1`` keeps the optimal planners optimal; ``w > 1`` is weighted A*).
* ``dynamic`` -- Eq. (5) exactly as printed: ``h* = w d`` with ``d`` the start-goal distance and
  ``w = 1 + r/d`` if ``r <= d/6`` else ``1 + 3r/d``, ``r`` the node's distance to its search's target
  (the goal going forward, the start going backward). So ``h* = d + r`` near the target and ``d + 3r``
  away from it: the constant ``d`` does not change the order within one open list; the effect is a weight of
  3 far from the target and 1 near it, with a jump at ``r = d/6``.
* ``dynamic-r`` -- the common reading that multiplies ``w`` by the node's own distance: ``h* = w r`` with
  the same ``w``, so ``h* = r + r^2/d`` or ``r + 3 r^2/d`` (a weight up to 4 at ``r = d``).

Both dynamic forms are inadmissible: their paths are never called optimal. ``r`` and ``d`` use the distance
chosen by ``heuristic`` (the paper uses Euclidean).
"""

from __future__ import annotations

import math

from numba import njit

H_OCTILE = 0
H_EUCLIDEAN = 1
H_MANHATTAN = 2
H_CHEBYSHEV = 3

HEURISTICS = {"octile": H_OCTILE, "euclidean": H_EUCLIDEAN, "manhattan": H_MANHATTAN, "chebyshev": H_CHEBYSHEV}
#: Heuristics that never overestimate on the 8-connected grid.
ADMISSIBLE = frozenset({"octile", "euclidean", "chebyshev"})

W_CONSTANT = 0
W_DYNAMIC = 1  # Eq. (5) as printed
W_DYNAMIC_R = 2  # w multiplied by the node's own distance

WEIGHTS = {"dynamic": W_DYNAMIC, "dynamic-r": W_DYNAMIC_R}

SQRT2_M1 = math.sqrt(2.0) - 1.0


@njit(cache=True, inline="always")
def distance(kind, dx, dy):
    """Distance of an offset ``(dx, dy)`` (cells, any sign) under heuristic ``kind``."""
    ax = abs(dx)
    ay = abs(dy)
    if kind == H_OCTILE:
        if ax < ay:
            return ay + SQRT2_M1 * ax
        return ax + SQRT2_M1 * ay
    if kind == H_EUCLIDEAN:
        return math.sqrt(ax * ax + ay * ay)
    if kind == H_MANHATTAN:
        return float(ax + ay)
    return float(max(ax, ay))


@njit(cache=True, inline="always")
def weighted(kind, wmode, wconst, d_sg, dx, dy):
    """``h*`` of a node at offset ``(dx, dy)`` from its search's target; ``d_sg`` is the start-goal distance
    under the same ``kind``."""
    r = distance(kind, dx, dy)
    if wmode == W_CONSTANT:
        return wconst * r
    if d_sg <= 0.0:
        return r
    if r <= d_sg / 6.0:
        w = 1.0 + r / d_sg
    else:
        w = 1.0 + 3.0 * r / d_sg
    if wmode == W_DYNAMIC:
        return w * d_sg
    return w * r


def dynamic_weight(r: float, d: float) -> float:
    """The weight factor ``w`` of Eq. (5) for a node at distance ``r`` from its target (``d`` start-goal)."""
    if d <= 0:
        return 1.0
    return 1.0 + r / d if r <= d / 6.0 else 1.0 + 3.0 * r / d
