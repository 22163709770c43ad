"""A*'s expansion policy: the (up to) 8 neighbours of a cell under the movement model.

The movement model, defined here once: a cardinal move costs 1 and needs the target cell free; a diagonal
move costs sqrt(2), needs the target free and

* without corner cutting (default, the MovingAI/GPPC rule): **both** cardinal cells it passes between free;
* with corner cutting: **at least one** of them free.
"""

from __future__ import annotations

from numba import njit

from ibjps.search.state import S_PCELL, S_PG, SQRT2, relax, visit

# the 8 moves as (dx, dy); cardinal first
MOVES_DX = (1, -1, 0, 0, 1, -1, 1, -1)
MOVES_DY = (0, 0, 1, -1, 1, 1, -1, -1)


@njit(cache=True, inline="always")
def diagonal_ok(pas, i, sx, sy, corner_cut):
    """Whether the diagonal move from padded index ``i`` by ``sx`` (+-1) and ``sy`` (+-Wp) is legal."""
    if pas[i + sx + sy] == 0:
        return False
    if corner_cut:
        return pas[i + sx] != 0 or pas[i + sy] != 0
    return pas[i + sx] != 0 and pas[i + sy] != 0


@njit(cache=True, inline="always")
def expand_neighbours(S, M, Wp, d, slot, ix, iy, tx, ty, corner_cut, bidir, hk, wmode, wconst, d_sg):
    """Offer every legal neighbour of node ``slot`` (at padded ``ix, iy``); -1 when the pool is full, else 0."""
    pas = M[0]
    i = S[S_PCELL][d, slot]
    g = S[S_PG][d, slot]
    for k in range(8):
        dx = MOVES_DX[k]
        dy = MOVES_DY[k]
        sy = dy * Wp
        j = i + dx + sy
        if dx != 0 and dy != 0:
            if not diagonal_ok(pas, i, dx, sy, corner_cut):
                continue
            cost = SQRT2
        else:
            if pas[j] == 0:
                continue
            cost = 1.0
        if relax(S, d, j, ix + dx, iy + dy, g + cost, slot, tx, ty, hk, wmode, wconst, d_sg) < 0:
            return -1
        if bidir:
            visit(S, d, j, slot, Wp)
    return 0
