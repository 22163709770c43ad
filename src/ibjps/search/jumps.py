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

from ibjps.search.bitscan import scan_line
from ibjps.search.neighbours import diagonal_ok
from ibjps.search.state import octile_idx, relax, visit


@njit(cache=True)
def jump_straight(S, M, Wp, i, step, side, target, corner_cut, record, d, origin):
    """Scan from padded index ``i`` by ``step`` (+-1 or +-Wp; ``side`` is the perpendicular unit). Returns the
    jump point's index or -1 when the scan runs into an obstacle. The scan itself is block-based
    (:func:`ibjps.search.bitscan.scan_line`); with ``record`` the scanned cells are then walked one by one
    and recorded for the bidirectional meeting test."""
    y, x = divmod(i, Wp)
    ty, tx = divmod(target, Wp)
    if step == 1 or step == -1:
        direction = step
        line, pos, t_line, t_pos, unit = y, x, ty, tx, 1
        r = scan_line(M[1], y, x, direction, corner_cut)
    else:
        direction = 1 if step > 0 else -1
        line, pos, t_line, t_pos, unit = x, y, tx, ty, Wp
        r = scan_line(M[2], x, y, direction, corner_cut)
    stop = r if r >= 0 else -r - 1
    if t_line == line and (t_pos - pos) * direction > 0 and (stop - t_pos) * direction >= 0:
        end = target  # the target comes first (it is free, so it is never the blocked stop cell)
        last = t_pos
    elif r >= 0:
        end = i + (stop - pos) * unit
        last = stop
    else:
        end = -1
        last = stop - direction
    if record:
        c = i
        for _ in range((last - pos) * direction):
            c += step
            visit(S, d, c, origin, Wp)
    return end


@njit(cache=True)
def jump_diagonal(S, M, Wp, i, sx, sy, target, corner_cut, bidir, d, origin):
    """Jump diagonally by ``sx`` (+-1) and ``sy`` (+-Wp). Returns the jump point's index or -1."""
    pas = M[0]
    while True:
        if not diagonal_ok(pas, i, sx, sy, corner_cut):
            return -1
        i += sx + sy
        if bidir:
            visit(S, d, i, origin, Wp)
        if i == target:
            return i
        if corner_cut and (
            (pas[i - sx] == 0 and pas[i - sx + sy] != 0) or (pas[i - sy] == 0 and pas[i + sx - sy] != 0)
        ):
            return i
        # the straight probes from a diagonal cell are not recorded: the diagonal cells are, and a cell of
        # such a probe is recorded once this diagonal cell, a jump point then, is expanded. That keeps the
        # bidirectional bookkeeping O(length) per jump instead of O(area swept).
        if jump_straight(S, M, Wp, i, sx, Wp, target, corner_cut, False, d, origin) >= 0:
            return i
        if jump_straight(S, M, Wp, i, sy, 1, target, corner_cut, False, d, origin) >= 0:
            return i


@njit(cache=True)
def _try(S, M, Wp, d, slot, i, g, dx, dy, target, corner_cut, bidir, hk, wmode, wconst, d_sg):
    """Jump from node ``slot`` (at ``i``) in direction (dx, dy) and offer the jump point; -1 = pool full."""
    if dx != 0 and dy != 0:
        j = jump_diagonal(S, M, Wp, i, dx, dy * Wp, target, corner_cut, bidir, d, slot)
    elif dx != 0:
        j = jump_straight(S, M, Wp, i, dx, Wp, target, corner_cut, bidir, d, slot)
    else:
        j = jump_straight(S, M, Wp, i, dy * Wp, 1, target, corner_cut, bidir, d, slot)
    if j < 0:
        return 0
    s = relax(S, d, j, g + octile_idx(i, j, Wp), slot, target, Wp, hk, wmode, wconst, d_sg)
    if s < 0:
        return -1
    if bidir:
        visit(S, d, j, slot, Wp)  # again, now that the jump point is a node with its (maybe better) g
    return 0


@njit(cache=True)
def expand_jumps(S, M, Wp, d, slot, target, corner_cut, bidir, hk, wmode, wconst, d_sg):
    """Offer the jump points reachable from node ``slot`` in its unpruned directions; -1 = pool full."""
    pas = M[0]
    i = S[2][d, slot]
    g = S[6][d, slot]
    p = S[3][d, slot]
    if p < 0:  # the root: every direction
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                if (dx != 0 or dy != 0) and _try(
                    S, M, Wp, d, slot, i, g, dx, dy, target, corner_cut, bidir, hk, wmode, wconst, d_sg
                ) < 0:
                    return -1
        return 0
    iy, ix = divmod(i, Wp)
    py, px = divmod(S[2][d, p], Wp)
    dx = (ix > px) - (ix < px)
    dy = (iy > py) - (iy < py)
    r = 0
    if dx != 0 and dy != 0:
        r |= _try(S, M, Wp, d, slot, i, g, dx, 0, target, corner_cut, bidir, hk, wmode, wconst, d_sg)
        r |= _try(S, M, Wp, d, slot, i, g, 0, dy, target, corner_cut, bidir, hk, wmode, wconst, d_sg)
        r |= _try(S, M, Wp, d, slot, i, g, dx, dy, target, corner_cut, bidir, hk, wmode, wconst, d_sg)
        if corner_cut:
            if pas[i - dx] == 0 and pas[i - dx + dy * Wp] != 0:
                r |= _try(S, M, Wp, d, slot, i, g, -dx, dy, target, corner_cut, bidir, hk, wmode, wconst, d_sg)
            if pas[i - dy * Wp] == 0 and pas[i + dx - dy * Wp] != 0:
                r |= _try(S, M, Wp, d, slot, i, g, dx, -dy, target, corner_cut, bidir, hk, wmode, wconst, d_sg)
        return r
    # straight: (dx, dy) is a unit step; (ox, oy) runs over the two perpendicular unit steps
    r |= _try(S, M, Wp, d, slot, i, g, dx, dy, target, corner_cut, bidir, hk, wmode, wconst, d_sg)
    step = dx + dy * Wp
    for sgn in (-1, 1):
        ox = sgn if dx == 0 else 0
        oy = sgn if dy == 0 else 0
        side = ox + oy * Wp
        if corner_cut:
            if pas[i + side] == 0 and pas[i + step + side] != 0:
                r |= _try(S, M, Wp, d, slot, i, g, dx + ox, dy + oy, target, corner_cut, bidir, hk, wmode,
                          wconst, d_sg)
        elif pas[i - step + side] == 0 and pas[i + side] != 0:
            r |= _try(S, M, Wp, d, slot, i, g, ox, oy, target, corner_cut, bidir, hk, wmode, wconst, d_sg)
            r |= _try(S, M, Wp, d, slot, i, g, dx + ox, dy + oy, target, corner_cut, bidir, hk, wmode,
                      wconst, d_sg)
    return r
