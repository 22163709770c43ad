"""JPS's expansion policy (Harabor & Grastien 2011): straight and diagonal jumps with forced neighbours.

The policy offers, instead of a node's 8 neighbours, the next *jump points* in the directions that the
parent direction does not prune. Both movement models of :mod:`ibjps.search.neighbours` are supported:

* **no corner cutting** (default). Going straight east into cell ``x`` from ``x-1``: the cell north of
  ``x`` is a forced neighbour when the cell north of ``x-1`` is blocked and the one north of ``x`` is free
  (the diagonal ``x-1 -> north of x`` was illegal, so the only cost-2 way there is through ``x``); then
  north and north-east are searched from ``x``. A diagonal move has no forced neighbours in this model.
* **corner cutting**. Going east into ``x``: north-east is forced when north of ``x`` is blocked and
  north-east is free. Going diagonally (dx, dy) into ``x``: ``(-dx, dy)`` is forced when ``x - dx`` is
  blocked and ``x - dx + dy`` free, and symmetrically for ``(dx, -dy)``.

A diagonal jump stops at a cell from which one of its two straight components finds a jump point (the
paper's condition 3). Every jump is a single straight or diagonal run, so consecutive jump points are
joined by 8-direction runs. Jumps stop at ``target`` (the goal going forward, the start going backward).

In a bidirectional search the cells of straight jumps from a node and the cells of diagonal jumps are
recorded with :func:`ibjps.search.state.visit`, which is where the two frontiers are seen to cross.
"""

from __future__ import annotations

from numba import njit

from ibjps.search.bitscan import scan_stops
from ibjps.search.neighbours import diagonal_ok
from ibjps.search.state import S_PCELL, S_PG, S_PPARENT, SQRT2, relax, visit


@njit(cache=True, inline="always")
def jump_straight(S, M, Wp, i, x, y, dx, dy, tx, ty, corner_cut, record, d, origin):
    """Scan from padded cell ``i`` = ``(x, y)`` in the straight direction ``(dx, dy)``.

    Returns the number of steps to the jump point, or -1 when the scan runs into an obstacle first. The scan
    itself is block-based (:func:`ibjps.search.bitscan.scan_stops`, one word per 64 cells over the stop cells
    precomputed for the movement model); with ``record`` the scanned cells are
    then walked one by one and recorded for the bidirectional meeting test."""
    # M = (passable, free rows, free cols, stops east, west (rows), south, north (cols)) of the model in force
    if dy == 0:
        direction, line, pos, t_line, t_pos, step = dx, y, x, ty, tx, dx
        r = scan_stops(M[3] if dx > 0 else M[4], M[1], y, x, dx)
    else:
        direction, line, pos, t_line, t_pos, step = dy, x, y, tx, ty, dy * Wp
        r = scan_stops(M[5] if dy > 0 else M[6], M[2], x, y, dy)
    stop = r if r >= 0 else -r - 1
    if t_line == line and (t_pos - pos) * direction > 0 and (stop - t_pos) * direction >= 0:
        n = (t_pos - pos) * direction  # the target comes first (it is free: never the blocked stop cell)
        found = True
    elif r >= 0:
        n = (stop - pos) * direction
        found = True
    else:
        n = (stop - pos) * direction - 1
        found = False
    if record:
        c = i
        for _ in range(n):
            c += step
            visit(S, d, c, origin, Wp)
    return n if found else -1


@njit(cache=True, inline="always")
def jump_diagonal(S, M, Wp, i, x, y, dx, dy, tx, ty, corner_cut, record, d, origin):
    """Jump diagonally from padded cell ``i`` = ``(x, y)`` by ``(dx, dy)``. Returns the number of diagonal
    steps to the jump point or -1."""
    pas = M[0]
    sx = dx
    sy = dy * Wp
    k = 0
    while True:
        if not diagonal_ok(pas, i, sx, sy, corner_cut):
            return -1
        i += sx + sy
        x += dx
        y += dy
        k += 1
        if record:
            visit(S, d, i, origin, Wp)
        if x == tx and y == ty:
            return k
        if corner_cut and (
            (pas[i - sx] == 0 and pas[i - sx + sy] != 0) or (pas[i - sy] == 0 and pas[i + sx - sy] != 0)
        ):
            return k
        # the straight probes from a diagonal cell are not recorded: the diagonal cells are, and a cell of
        # such a probe is recorded once this diagonal cell, a jump point then, is expanded. That keeps the
        # bidirectional bookkeeping O(length) per jump instead of O(area swept).
        for probe in range(2):
            if jump_straight(S, M, Wp, i, x, y, dx if probe == 0 else 0, dy if probe == 1 else 0, tx, ty,
                             corner_cut, False, d, origin) >= 0:
                return k


@njit(cache=True, inline="always")
def _try(S, M, Wp, d, slot, i, ix, iy, g, dx, dy, tx, ty, corner_cut, bidir, hk, wmode, wconst, d_sg):
    """Jump from node ``slot`` (at ``i`` = ``(ix, iy)``) in direction (dx, dy) and offer the jump point;
    -1 = pool full."""
    if dx != 0 and dy != 0:
        n = jump_diagonal(S, M, Wp, i, ix, iy, dx, dy, tx, ty, corner_cut, bidir, d, slot)
        cost = n * SQRT2
    else:
        n = jump_straight(S, M, Wp, i, ix, iy, dx, dy, tx, ty, corner_cut, bidir, d, slot)
        cost = float(n)
    if n < 0:
        return 0
    j = i + n * (dx + dy * Wp)
    if relax(S, d, j, ix + n * dx, iy + n * dy, g + cost, slot, tx, ty, hk, wmode, wconst, d_sg) < 0:
        return -1
    if bidir:
        visit(S, d, j, slot, Wp)  # again, now that the jump point is a node with its (maybe better) g
    return 0


@njit(cache=True, inline="always")
def _bit(dx, dy):
    return 1 << ((dy + 1) * 3 + dx + 1)


@njit(cache=True, inline="always")
def expand_jumps(S, M, Wp, d, slot, ix, iy, tx, ty, corner_cut, bidir, hk, wmode, wconst, d_sg):
    """Offer the jump points reachable from node ``slot`` (at padded ``ix, iy``) in its unpruned directions;
    -1 = pool full."""
    pas = M[0]
    i = S[S_PCELL][d, slot]
    p = S[S_PPARENT][d, slot]
    # the directions to search, as a 3x3 bit mask indexed by (dy + 1) * 3 + dx + 1
    if p < 0:  # the root: every direction
        mask = 0b111101111
    else:
        py, px = divmod(S[S_PCELL][d, p], Wp)
        dx = (ix > px) - (ix < px)
        dy = (iy > py) - (iy < py)
        if dx != 0 and dy != 0:
            mask = _bit(dx, 0) | _bit(0, dy) | _bit(dx, dy)
            if corner_cut:
                if pas[i - dx] == 0 and pas[i - dx + dy * Wp] != 0:
                    mask |= _bit(-dx, dy)
                if pas[i - dy * Wp] == 0 and pas[i + dx - dy * Wp] != 0:
                    mask |= _bit(dx, -dy)
        else:
            mask = _bit(dx, dy)
            step = dx + dy * Wp
            for sgn in (-1, 1):
                ox = sgn if dx == 0 else 0  # (ox, oy): one of the two perpendicular unit steps
                oy = sgn if dy == 0 else 0
                side = ox + oy * Wp
                if corner_cut:
                    if pas[i + side] == 0 and pas[i + step + side] != 0:
                        mask |= _bit(dx + ox, dy + oy)
                elif pas[i - step + side] == 0 and pas[i + side] != 0:
                    mask |= _bit(ox, oy) | _bit(dx + ox, dy + oy)
    g = S[S_PG][d, slot]
    for k in range(9):
        if mask & (1 << k):
            if _try(S, M, Wp, d, slot, i, ix, iy, g, k % 3 - 1, k // 3 - 1, tx, ty, corner_cut, bidir, hk, wmode,
                    wconst, d_sg) < 0:
                return -1
    return 0
