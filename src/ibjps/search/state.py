"""Search state over flat arrays: per-cell records, a node pool and a binary-heap open list.

Every kernel works on a *padded* grid: one ring of blocked cells around the map, so a neighbour lookup never
needs a bounds check. Cell ``(x, y)`` of the map is index ``(y + 1) * Wp + (x + 1)`` with ``Wp = width + 2``.

Per cell (the only state that scales with the map), one int32 record ``cells[i] = (stamp, ref_forward)``
for a one-directional search (8 bytes per cell) and ``(stamp, ref_forward, ref_backward)`` once a
bidirectional one has run (12 bytes), so that one cache line answers everything about a cell:

* ``stamp``: the query in which the record was last written. A record whose stamp is not the current one
  is treated as empty, so starting a query costs O(1), not O(map); the array is cleared only when the
  counter wraps (after 2**31 queries).
* ``ref`` of direction ``d`` (0 = forward from the start, 1 = backward from the goal): ``-1`` untouched,
  ``2 * slot`` when the cell is node ``slot`` of that direction's pool, ``2 * slot + 1`` when a move or jump
  of that direction *reached* the cell from node ``slot``. A reached cell's cost is then
  ``g[slot] + octile(slot's cell, cell)``, because a recorded jump is a single straight or diagonal run.
  The bidirectional search uses these marks to see where the two frontiers cross between jump points.

Per node (grows with the nodes a query touches, not with the map): cell, parent slot, closed flag and g.
The open list is a binary heap whose entries carry their own keys ``(f, g, slot)``, so sifting reads
contiguous memory; an improved node is pushed again and the stale entry skipped when popped (lazy deletion).
When a pool or heap is full the kernel returns ``STATUS_POOL_FULL`` and the caller grows the full one and
runs the query again.

The state is passed to the kernels as one tuple ``S`` of arrays (indices ``S_*`` below), which numba
compiles and caches like any array argument.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ibjps.search.heuristics import weighted
from ibjps.search.nrt import njit_no_nrt

SQRT2 = np.sqrt(2.0)
#: Costs closer than this count as equal (path costs are sums of 1 and sqrt(2)).
EPS = 1e-9

STATUS_DONE = 0
STATUS_POOL_FULL = 2
#: a bidirectional search was given per-cell records without a backward reference (see :func:`grow_pool`)
STATUS_STATE_TOO_NARROW = 3

# the arrays of S
S_CELLS = 0  # (n_cells, 1 + directions) int32: stamp, ref forward[, ref backward]
S_PCELL = 1  # (2, cap) int32: node -> padded cell index
S_PPARENT = 2  # (2, cap) int32: node -> parent slot (-1 for a root)
S_PCLOSED = 3  # (2, cap) uint8
S_PG = 4  # (2, cap) float64: cost from the root
S_HF = 5  # (2, hcap) float64: heap entry key f
S_HG = 6  # (2, hcap) float64: heap entry g (tie-break, and staleness test)
S_HSLOT = 7  # (2, hcap) int32: heap entry node
S_CNT = 8  # int64 counters, indices C_* below
S_BEST = 9  # float64: [0] = best meeting cost U

# indices into the counters S[S_CNT]
C_POOL = 0  # +d: nodes in the pool of direction d
C_HEAP = 2  # +d: entries in the open list of direction d
C_STAMP = 4  # the current query stamp
C_EXPANDED = 5  # +d
C_GENERATED = 7  # +d
C_MEET_CELL = 9
C_MEET_REF = 10  # +d: ref of direction d at the meeting cell
N_COUNTERS = 16


def new_state(n_cells_padded: int, capacity: int, directions: int = 1):
    """Allocate the search state for a padded grid of ``n_cells_padded`` cells, with node pools and heaps of
    ``capacity`` entries for ``directions`` (1, or 2 for bidirectional searches)."""
    cells = np.zeros((n_cells_padded, 1 + directions), dtype=np.int32)
    return ((cells,) + new_pool(capacity, capacity, directions)
            + (np.zeros(N_COUNTERS, dtype=np.int64), np.zeros(2, dtype=np.float64)))


def new_pool(capacity: int, heap_capacity: int, directions: int):
    """The per-node and heap arrays, one row per direction. A unidirectional search has only row 0: the
    caller must give a bidirectional search two rows (the kernels do not check)."""
    n, h = capacity, heap_capacity
    return (
        np.zeros((directions, n), dtype=np.int32),  # pcell
        np.zeros((directions, n), dtype=np.int32),  # pparent
        np.zeros((directions, n), dtype=np.uint8),  # pclosed
        np.zeros((directions, n), dtype=np.float64),  # pg
        np.zeros((directions, h), dtype=np.float64),  # heap f
        np.zeros((directions, h), dtype=np.float64),  # heap g
        np.zeros((directions, h), dtype=np.int32),  # heap slot
    )


def pool_shape(S) -> tuple[int, int, int]:
    """(directions, node capacity, heap capacity) of ``S``."""
    return S[S_PCELL].shape[0], S[S_PCELL].shape[1], S[S_HSLOT].shape[1]


def grow_pool(S, capacity: int, heap_capacity: int, directions: int):
    """``S`` with new node pools and heaps (empty). The per-cell records are kept, unless ``directions`` needs
    a column they lack: then they are allocated afresh, all zero, which reads as "empty" because the query
    stamp (kept in the counters) is never 0 during a query."""
    cells = S[S_CELLS]
    if cells.shape[1] < 1 + directions:
        cells = np.zeros((cells.shape[0], 1 + directions), dtype=np.int32)
    return (cells,) + new_pool(capacity, heap_capacity, directions) + (S[S_CNT], S[S_BEST])


def state_nbytes(S) -> tuple[int, int]:
    """(bytes that scale with the map, bytes of the node pools and heaps)."""
    return S[S_CELLS].nbytes, sum(a.nbytes for a in S[S_PCELL:S_CNT])


# ----------------------------------------------------------------------------- query lifecycle
@njit_no_nrt(cache=True)
def begin_query(S):
    """Start a new query: O(1) except when the stamp counter wraps."""
    cnt = S[S_CNT]
    s = cnt[C_STAMP] + 1
    if s > 2147483647:
        S[S_CELLS][:, 0] = 0
        s = 1
    cnt[:] = 0
    cnt[C_STAMP] = s
    cnt[C_MEET_CELL] = -1
    S[S_BEST][0] = np.inf  # best meeting cost U


@njit(cache=True, inline="always")
def get_ref(S, d, i):
    """Direction ``d``'s reference of cell ``i`` in the current query (making the record current)."""
    cells = S[S_CELLS]
    cur = np.int32(S[S_CNT][C_STAMP])
    if cells[i, 0] != cur:
        cells[i, 0] = cur
        cells[i, 1] = -1
        if cells.shape[1] > 2:  # one-directional records have no backward reference
            cells[i, 2] = -1
    return cells[i, 1 + d]


# ----------------------------------------------------------------------------- binary heap (lazy deletion)
@njit(cache=True, inline="always")
def _before(hf, hg, d, a, b):
    # smaller f first; among equal f the deeper entry (larger g) first, as warthog does
    fa = hf[d, a]
    fb = hf[d, b]
    return fa < fb or (fa == fb and hg[d, a] > hg[d, b])


@njit(cache=True, inline="always")
def heap_push(S, d, slot, f, g):
    """Push an entry; False when the heap is full."""
    hf, hg, hs, cnt = S[S_HF], S[S_HG], S[S_HSLOT], S[S_CNT]
    pos = cnt[C_HEAP + d]
    if pos >= hs.shape[1]:
        return False
    cnt[C_HEAP + d] = pos + 1
    cnt[C_GENERATED + d] += 1
    while pos > 0:
        up = (pos - 1) >> 1
        if not (f < hf[d, up] or (f == hf[d, up] and g > hg[d, up])):
            break
        hf[d, pos] = hf[d, up]
        hg[d, pos] = hg[d, up]
        hs[d, pos] = hs[d, up]
        pos = up
    hf[d, pos] = f
    hg[d, pos] = g
    hs[d, pos] = slot
    return True


@njit(cache=True, inline="always")
def _heap_remove_top(S, d):
    hf, hg, hs, cnt = S[S_HF], S[S_HG], S[S_HSLOT], S[S_CNT]
    n = cnt[C_HEAP + d] - 1
    cnt[C_HEAP + d] = n
    if n == 0:
        return
    f = hf[d, n]
    g = hg[d, n]
    slot = hs[d, n]
    pos = 0
    while True:
        child = 2 * pos + 1
        if child >= n:
            break
        if child + 1 < n and _before(hf, hg, d, child + 1, child):
            child += 1
        if not (hf[d, child] < f or (hf[d, child] == f and hg[d, child] > g)):
            break
        hf[d, pos] = hf[d, child]
        hg[d, pos] = hg[d, child]
        hs[d, pos] = hs[d, child]
        pos = child
    hf[d, pos] = f
    hg[d, pos] = g
    hs[d, pos] = slot


@njit(cache=True, inline="always")
def _drop_stale(S, d):
    """Remove top entries that are outdated (the node was closed or improved since they were pushed)."""
    hg, hs, pclosed, pg, cnt = S[S_HG], S[S_HSLOT], S[S_PCLOSED], S[S_PG], S[S_CNT]
    while cnt[C_HEAP + d] > 0:
        slot = hs[d, 0]
        if pclosed[d, slot] == 0 and hg[d, 0] <= pg[d, slot]:
            return
        _heap_remove_top(S, d)


@njit(cache=True, inline="always")
def heap_pop(S, d):
    """The node of the best live entry (the caller has called :func:`heap_min_f`, which drops stale ones)."""
    slot = S[S_HSLOT][d, 0]
    _heap_remove_top(S, d)
    return slot


@njit(cache=True, inline="always")
def heap_min_f(S, d):
    """Smallest live f of direction ``d`` (inf when its open list is empty); drops stale entries."""
    _drop_stale(S, d)
    if S[S_CNT][C_HEAP + d] == 0:
        return np.inf
    return S[S_HF][d, 0]


@njit(cache=True, inline="always")
def heap_size(S, d):
    _drop_stale(S, d)
    return S[S_CNT][C_HEAP + d]


# ----------------------------------------------------------------------------- nodes
@njit(cache=True, inline="always")
def add_or_improve(S, d, cell, g, h, parent):
    """Offer ``cell`` to direction ``d`` with cost ``g`` through node ``parent`` (heuristic ``h``).

    Returns the node's slot, or -1 when the pool or heap is full. A node whose g improves is pushed again
    (re-opened if it was closed: only inconsistent, weighted heuristics can make that happen).
    """
    cells, pcell, pparent, pclosed, pg, cnt = S[S_CELLS], S[S_PCELL], S[S_PPARENT], S[S_PCLOSED], S[S_PG], S[S_CNT]
    r = get_ref(S, d, cell)
    if r >= 0 and (r & 1) == 0:
        slot = r >> 1
        if g < pg[d, slot] - EPS:
            pg[d, slot] = g
            pparent[d, slot] = parent
            pclosed[d, slot] = 0
            if not heap_push(S, d, slot, g + h, g):
                return -1
        return slot
    slot = cnt[C_POOL + d]
    if slot >= pcell.shape[1]:
        return -1
    if not heap_push(S, d, slot, g + h, g):
        return -1
    cnt[C_POOL + d] = slot + 1
    pcell[d, slot] = cell
    pparent[d, slot] = parent
    pclosed[d, slot] = 0
    pg[d, slot] = g
    cells[cell, 1 + d] = 2 * slot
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
    g = S[S_PG][d, slot]
    if r & 1:
        g += octile_idx(S[S_PCELL][d, slot], cell, Wp)
    return g


@njit(cache=True, inline="always")
def _meeting(S, d, cell, r_own, r_other, Wp):
    total = ref_cost(S, d, r_own, cell, Wp) + ref_cost(S, 1 - d, r_other, cell, Wp)
    if total < S[S_BEST][0] - EPS:
        cnt = S[S_CNT]
        S[S_BEST][0] = total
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
    cells = S[S_CELLS]
    cur = np.int32(S[S_CNT][C_STAMP])
    if cells[cell, 0] != cur:  # first touch in this query: nobody else has been here
        cells[cell, 0] = cur
        cells[cell, 1 + d] = 2 * origin + 1
        cells[cell, 2 - d] = -1
        return
    r_own = cells[cell, 1 + d]
    if r_own < 0:
        r_own = 2 * origin + 1
        cells[cell, 1 + d] = r_own
    r_other = cells[cell, 2 - d]
    if r_other >= 0:
        _meeting(S, d, cell, r_own, r_other, Wp)


@njit(cache=True, inline="always")
def relax(S, d, cell, cx, cy, g, parent, tx, ty, hk, wmode, wconst, d_sg):
    """Offer ``cell`` (at padded coordinates ``cx, cy``) at cost ``g`` to direction ``d``, with the heuristic
    towards ``(tx, ty)``; -1 = pool full. Coordinates are passed along, not divided out of indices: a 64-bit
    division costs more than the rest of a relaxation."""
    h = weighted(hk, wmode, wconst, d_sg, cx - tx, cy - ty)
    return add_or_improve(S, d, cell, g, h, parent)
