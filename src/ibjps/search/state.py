"""Search state over flat arrays: per-cell references, a node pool and a binary-heap open list.

Every kernel works on a *padded* grid: one ring of blocked cells around the map, so a neighbour lookup never
needs a bounds check. Cell ``(x, y)`` of the map is index ``(y + 1) * Wp + (x + 1)`` with ``Wp = width + 2``.

Per cell (the only state that scales with the map, 10 bytes per cell):

* ``stamp[i]`` (uint16): the query in which the cell's references were last written. A cell whose stamp is
  not the current one is treated as untouched, so starting a new query costs O(1), not O(map); the whole
  array is cleared only when the 16-bit counter wraps, once every 65,535 queries.
* ``ref[i, d]`` (int32) for direction ``d`` (0 = forward from the start, 1 = backward from the goal):
  ``-1`` untouched, ``2 * slot`` when the cell is node ``slot`` of that direction's pool, ``2 * slot + 1``
  when a jump of that direction *scanned* the cell, starting from node ``slot``. A scanned cell's cost is
  then ``g[slot] + octile(slot's cell, cell)`` because every jump runs diagonally first and straight after,
  which is an octile-shortest shape. The bidirectional search uses these marks to see where the two
  frontiers cross between jump points.

Per node (grows with the nodes a query touches, not with the map): cell, parent slot, heap position, closed
flag, g and f. When a pool is full the kernel returns ``STATUS_POOL_FULL`` and the caller grows the pool and
runs the query again.

The state is passed to the kernels as one tuple ``S`` of arrays (see :func:`new_state`), which numba
compiles and caches like any array argument.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ibjps.search.heuristics import weighted

SQRT2 = np.sqrt(2.0)
#: Costs closer than this count as equal (path costs are sums of 1 and sqrt(2)).
EPS = 1e-9

STATUS_DONE = 0
STATUS_POOL_FULL = 2

# indices into the int64 counter array ``cnt``
C_POOL = 0  # +d: nodes in the pool of direction d
C_HEAP = 2  # +d: entries in the open list of direction d
C_STAMP = 4  # the current query stamp
C_EXPANDED = 5  # +d
C_GENERATED = 7  # +d
C_MEET_CELL = 9
C_MEET_REF = 10  # +d: ref (as in ``ref``) of direction d at the meeting cell


def new_state(n_cells_padded: int, capacity: int):
    """Allocate the search state for a padded grid of ``n_cells_padded`` cells and ``capacity`` nodes per
    direction."""
    stamp = np.zeros(n_cells_padded, dtype=np.uint16)
    ref = np.full((n_cells_padded, 2), -1, dtype=np.int32)  # both directions of a cell side by side
    return (stamp, ref) + new_pool(capacity) + (np.zeros(16, dtype=np.int64), np.zeros(2, dtype=np.float64))


def new_pool(capacity: int):
    """The per-node arrays of both directions: cell, parent, heap position, closed, g, f, heap."""
    return (
        np.zeros((2, capacity), dtype=np.int32),  # pcell
        np.zeros((2, capacity), dtype=np.int32),  # pparent
        np.zeros((2, capacity), dtype=np.int32),  # phpos
        np.zeros((2, capacity), dtype=np.uint8),  # pclosed
        np.zeros((2, capacity), dtype=np.float64),  # pg
        np.zeros((2, capacity), dtype=np.float64),  # pf
        np.zeros((2, capacity), dtype=np.int32),  # heap (slots)
    )


def state_nbytes(S) -> tuple[int, int]:
    """(bytes that scale with the map, bytes of the node pools)."""
    per_cell = S[0].nbytes + S[1].nbytes
    return per_cell, sum(a.nbytes for a in S[2:9])


# ----------------------------------------------------------------------------- query lifecycle
@njit(cache=True)
def begin_query(S):
    """Start a new query: O(1) except when the 16-bit stamp wraps."""
    stamp = S[0]
    cnt = S[9]
    s = cnt[C_STAMP] + 1
    if s > 65535:
        stamp[:] = 0
        s = 1
    cnt[C_STAMP] = s
    for k in range(16):
        if k != C_STAMP:
            cnt[k] = 0
    cnt[C_MEET_CELL] = -1
    S[10][0] = np.inf  # best meeting cost U
    S[10][1] = 0.0


@njit(cache=True, inline="always")
def touch(S, i):
    """Make cell ``i``'s references valid for the current query."""
    stamp, ref, cnt = S[0], S[1], S[9]
    cur = np.uint16(cnt[C_STAMP])
    if stamp[i] != cur:
        stamp[i] = cur
        ref[i, 0] = -1
        ref[i, 1] = -1


@njit(cache=True, inline="always")
def get_ref(S, d, i):
    touch(S, i)
    return S[1][i, d]


# ----------------------------------------------------------------------------- binary heap
@njit(cache=True, inline="always")
def _less(pg, pf, d, a, b):
    # smaller f first; among equal f the deeper node (larger g) first, as warthog does
    fa = pf[d, a]
    fb = pf[d, b]
    if fa < fb:
        return True
    if fa > fb:
        return False
    return pg[d, a] > pg[d, b]


@njit(cache=True)
def _sift_up(S, d, pos):
    phpos, pg, pf, heap = S[4], S[6], S[7], S[8]
    slot = heap[d, pos]
    while pos > 0:
        up = (pos - 1) >> 1
        other = heap[d, up]
        if not _less(pg, pf, d, slot, other):
            break
        heap[d, pos] = other
        phpos[d, other] = pos
        pos = up
    heap[d, pos] = slot
    phpos[d, slot] = pos


@njit(cache=True)
def _sift_down(S, d, pos):
    phpos, pg, pf, heap, cnt = S[4], S[6], S[7], S[8], S[9]
    n = cnt[C_HEAP + d]
    slot = heap[d, pos]
    while True:
        child = 2 * pos + 1
        if child >= n:
            break
        if child + 1 < n and _less(pg, pf, d, heap[d, child + 1], heap[d, child]):
            child += 1
        other = heap[d, child]
        if not _less(pg, pf, d, other, slot):
            break
        heap[d, pos] = other
        phpos[d, other] = pos
        pos = child
    heap[d, pos] = slot
    phpos[d, slot] = pos


@njit(cache=True)
def heap_push(S, d, slot):
    heap, cnt = S[8], S[9]
    n = cnt[C_HEAP + d]
    heap[d, n] = slot
    cnt[C_HEAP + d] = n + 1
    cnt[C_GENERATED + d] += 1
    _sift_up(S, d, n)


@njit(cache=True)
def heap_pop(S, d):
    heap, cnt = S[8], S[9]
    top = heap[d, 0]
    n = cnt[C_HEAP + d] - 1
    cnt[C_HEAP + d] = n
    if n > 0:
        heap[d, 0] = heap[d, n]
        _sift_down(S, d, 0)
    S[4][d, top] = -1
    return top


@njit(cache=True, inline="always")
def heap_min_f(S, d):
    if S[9][C_HEAP + d] == 0:
        return np.inf
    return S[7][d, S[8][d, 0]]


# ----------------------------------------------------------------------------- nodes
@njit(cache=True)
def add_or_improve(S, d, cell, g, h, parent):
    """Offer ``cell`` to direction ``d`` with cost ``g`` through node ``parent`` (heuristic ``h``).

    Returns the node's slot, or -1 when the pool is full. A node whose g improves is moved up in the open
    list, or re-opened if it was closed (only inconsistent, weighted heuristics can make that happen).
    """
    ref, pcell, pparent, phpos, pclosed, pg, pf, cnt = S[1], S[2], S[3], S[4], S[5], S[6], S[7], S[9]
    r = get_ref(S, d, cell)
    if r >= 0 and (r & 1) == 0:
        slot = r >> 1
        if g < pg[d, slot] - EPS:
            pg[d, slot] = g
            pf[d, slot] = g + h
            pparent[d, slot] = parent
            if pclosed[d, slot]:
                pclosed[d, slot] = 0
                heap_push(S, d, slot)
            else:
                _sift_up(S, d, phpos[d, slot])
        return slot
    slot = cnt[C_POOL + d]
    if slot >= pcell.shape[1]:
        return -1
    cnt[C_POOL + d] = slot + 1
    pcell[d, slot] = cell
    pparent[d, slot] = parent
    pclosed[d, slot] = 0
    pg[d, slot] = g
    pf[d, slot] = g + h
    ref[cell, d] = 2 * slot
    heap_push(S, d, slot)
    return slot


@njit(cache=True, inline="always")
def octile_idx(a, b, Wp):
    ay, ax = divmod(a, Wp)
    by, bx = divmod(b, Wp)
    dx = abs(ax - bx)
    dy = abs(ay - by)
    if dx < dy:
        return dx * SQRT2 + (dy - dx)
    return dy * SQRT2 + (dx - dy)


@njit(cache=True, inline="always")
def ref_cost(S, d, r, cell, Wp):
    """The cost of reaching ``cell`` in direction ``d`` through reference ``r``."""
    slot = r >> 1
    g = S[6][d, slot]
    if r & 1:
        g += octile_idx(S[2][d, slot], cell, Wp)
    return g


@njit(cache=True)
def _meeting(S, d, cell, r_own, r_other, Wp):
    total = ref_cost(S, d, r_own, cell, Wp) + ref_cost(S, 1 - d, r_other, cell, Wp)
    if total < S[10][0] - EPS:
        cnt = S[9]
        S[10][0] = total
        cnt[C_MEET_CELL] = cell
        cnt[C_MEET_REF + d] = r_own
        cnt[C_MEET_REF + 1 - d] = r_other


@njit(cache=True, inline="always")
def visit(S, d, cell, origin, Wp):
    """Record that a move or jump of direction ``d`` from node ``origin`` reached ``cell``, and check whether
    the other direction has reached it too (a meeting of the two frontiers; the cheapest is kept).

    The first scan of a direction to reach a cell keeps its mark (an earlier expansion, usually the cheaper
    one); a node's own reference always wins. That only affects which meeting costs are seen, never the
    optimality of the result (see :mod:`ibjps.search.engine`).
    """
    stamp, ref = S[0], S[1]
    cur = np.uint16(S[9][C_STAMP])
    if stamp[cell] != cur:  # first touch in this query: nobody else has been here
        stamp[cell] = cur
        ref[cell, d] = 2 * origin + 1
        ref[cell, 1 - d] = -1
        return
    r_own = ref[cell, d]
    if r_own < 0:
        r_own = 2 * origin + 1
        ref[cell, d] = r_own
    r_other = ref[cell, 1 - d]
    if r_other >= 0:
        _meeting(S, d, cell, r_own, r_other, Wp)


@njit(cache=True, inline="always")
def relax(S, d, cell, g, parent, target, Wp, hk, wmode, wconst, d_sg):
    """Offer ``cell`` at cost ``g`` to direction ``d`` with the heuristic towards ``target``; -1 = pool full."""
    cy, cx = divmod(cell, Wp)
    ty, tx = divmod(target, Wp)
    h = weighted(hk, wmode, wconst, d_sg, cx - tx, cy - ty)
    return add_or_improve(S, d, cell, g, h, parent)
