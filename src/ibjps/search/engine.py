"""The one search loop: best-first search over the state of :mod:`ibjps.search.state`, composed by the caller
with an expansion policy (A*'s neighbours or JPS's jumps), a heuristic and a weight, run from one end or
from both.

Bidirectional search and its stopping rule
------------------------------------------
Both directions run the same policy; the backward one starts at the goal and targets the start (the
movement model is symmetric). Every cell a move or jump reaches is recorded, and when a cell has been reached
from both sides, ``g_forward + g_backward`` through it is the cost ``U`` of a real path; the best one is
kept. With an admissible, consistent heuristic each open list always holds a node on an optimal path with
its optimal ``g``, so its minimum ``f`` never exceeds the optimum ``C*``; stopping when
``U <= max(fmin_forward, fmin_backward)`` therefore gives ``U = C*``. (An exhausted open list has
``fmin = inf``.) Meeting detection only decides how early that happens, never whether the answer is optimal.
``meet_first`` instead stops at the first meeting, as the paper's BJPS does: that is not optimal.
With an inadmissible weight the same rule applies and gives no guarantee.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ibjps.search.heuristics import distance
from ibjps.search.jumps import expand_jumps
from ibjps.search.neighbours import expand_neighbours
from ibjps.search.nrt import njit_no_nrt
from ibjps.search.state import (
    C_EXPANDED,
    C_MEET_CELL,
    C_MEET_REF,
    C_POOL,
    EPS,
    S_BEST,
    S_CELLS,
    S_CNT,
    S_PCELL,
    S_PCLOSED,
    S_PG,
    S_PPARENT,
    STATUS_DONE,
    STATUS_POOL_FULL,
    STATUS_STATE_TOO_NARROW,
    begin_query,
    heap_min_f,
    heap_pop,
    heap_size,
    relax,
)

POLICY_NEIGHBOURS = 0
POLICY_JUMPS = 1


@njit(cache=True, inline="always")
def _expand(S, M, Wp, policy, d, slot, ix, iy, tx, ty, corner_cut, bidir, hk, wmode, wconst, d_sg):
    if policy == POLICY_JUMPS:
        return expand_jumps(S, M, Wp, d, slot, ix, iy, tx, ty, corner_cut, bidir, hk, wmode, wconst, d_sg)
    return expand_neighbours(S, M, Wp, d, slot, ix, iy, tx, ty, corner_cut, bidir, hk, wmode, wconst, d_sg)


# The search allocates nothing, so it is compiled without numba's reference counting (7x faster per
# expansion; see ibjps.search.nrt).
@njit_no_nrt(cache=True)
def search(S, M, Wp, start, goal, policy, bidir, meet_first, corner_cut, hk, wmode, wconst):
    """Run one query between padded indices ``start`` and ``goal`` (both free, distinct).

    Returns ``STATUS_DONE`` (the result, found or not, is in ``S``), ``STATUS_POOL_FULL``, or
    ``STATUS_STATE_TOO_NARROW`` for a bidirectional search on one-directional state.
    """
    if bidir and (S[S_CELLS].shape[1] < 3 or S[S_PCELL].shape[0] < 2):
        return STATUS_STATE_TOO_NARROW  # it would write past the records: refuse instead
    begin_query(S)
    cnt = S[S_CNT]
    best = S[S_BEST]
    sy, sx = divmod(start, Wp)
    gy, gx = divmod(goal, Wp)
    d_sg = distance(hk, sx - gx, sy - gy)
    relax(S, 0, start, sx, sy, 0.0, -1, gx, gy, hk, wmode, wconst, d_sg)
    if bidir:
        relax(S, 1, goal, gx, gy, 0.0, -1, sx, sy, hk, wmode, wconst, d_sg)
    while True:
        if bidir:
            if best[0] < np.inf:
                if meet_first:
                    break
                if best[0] <= max(heap_min_f(S, 0), heap_min_f(S, 1)) + EPS:
                    break
            nf = heap_size(S, 0)
            nb = heap_size(S, 1)
            if nf == 0 or nb == 0:
                break  # one side exhausted without meeting: unreachable (a meeting would have U < inf)
            d = 0 if nf <= nb else 1  # expand the smaller frontier (Pohl's cardinality rule)
        else:
            if heap_size(S, 0) == 0:
                break
            d = 0
        slot = heap_pop(S, d)
        S[S_PCLOSED][d, slot] = 1
        cnt[C_EXPANDED + d] += 1
        if not bidir and S[S_PCELL][0, slot] == goal:
            best[0] = S[S_PG][0, slot]
            cnt[C_MEET_CELL] = goal
            cnt[C_MEET_REF] = 2 * slot
            cnt[C_MEET_REF + 1] = -1
            break
        iy, ix = divmod(S[S_PCELL][d, slot], Wp)
        tx, ty = (gx, gy) if d == 0 else (sx, sy)
        if _expand(S, M, Wp, policy, d, slot, ix, iy, tx, ty, corner_cut, bidir, hk, wmode, wconst, d_sg) < 0:
            return STATUS_POOL_FULL
    return STATUS_DONE


@njit(cache=True, inline="always")
def _corner(o, c, Wp):
    """The cell where a diagonal-first run from ``o`` to ``c`` turns straight, or -1 if it does not turn."""
    oy, ox = divmod(o, Wp)
    cy, cx = divmod(c, Wp)
    ax = abs(cx - ox)
    ay = abs(cy - oy)
    k = min(ax, ay)
    if k == 0 or ax == ay:
        return -1
    return (oy + k * ((cy > oy) - (cy < oy))) * Wp + ox + k * ((cx > ox) - (cx < ox))


@njit(cache=True)
def extract_path(S, Wp):
    """The waypoints (padded indices, start to goal) of the last query's path; empty if none."""
    cnt = S[S_CNT]
    pcell, pparent = S[S_PCELL], S[S_PPARENT]
    meet = cnt[C_MEET_CELL]
    if meet < 0:
        return np.empty(0, dtype=np.int64)
    n_max = cnt[C_POOL] + cnt[C_POOL + 1] + 6
    out = np.empty(n_max, dtype=np.int64)
    n = 0
    # forward half, collected backwards from the forward reference then reversed
    rf = cnt[C_MEET_REF]
    slot = rf >> 1
    while slot >= 0:
        out[n] = pcell[0, slot]
        n += 1
        slot = pparent[0, slot]
    out[:n] = out[:n][::-1].copy()
    if rf & 1:
        c = _corner(pcell[0, rf >> 1], meet, Wp)
        if c >= 0:
            out[n] = c
            n += 1
    if out[n - 1] != meet:
        out[n] = meet
        n += 1
    rb = cnt[C_MEET_REF + 1]
    if rb >= 0:
        if rb & 1:
            c = _corner(pcell[1, rb >> 1], meet, Wp)
            if c >= 0:
                out[n] = c
                n += 1
        slot = rb >> 1
        while slot >= 0:
            cell = pcell[1, slot]
            if out[n - 1] != cell:
                out[n] = cell
                n += 1
            slot = pparent[1, slot]
    return out[:n].copy()


@njit_no_nrt(cache=True)
def count_jump_points(S):
    """Distinct cells that entered an open list of either direction in the last query."""
    cnt, cells, pcell = S[S_CNT], S[S_CELLS], S[S_PCELL]
    nf = cnt[C_POOL]
    nb = cnt[C_POOL + 1]
    both = 0
    for k in range(nb):
        r = cells[pcell[1, k], 1]
        if r >= 0 and (r & 1) == 0:
            both += 1
    return nf + nb - both


@njit(cache=True)
def collect(S, Wp):
    """Everything a result needs from the last query, in one call: (waypoint indices, indices of the cells
    that entered an open list (forward then backward), distinct such cells)."""
    nf = S[S_CNT][C_POOL]
    nb = S[S_CNT][C_POOL + 1]
    opened = np.empty(nf + nb, dtype=np.int32)
    opened[:nf] = S[S_PCELL][0, :nf]
    opened[nf:] = S[S_PCELL][1, :nb]
    return extract_path(S, Wp), opened, count_jump_points(S)
