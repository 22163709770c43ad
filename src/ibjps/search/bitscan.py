"""Block-based straight scans: 64 cells per step over bitsets of the free cells (Harabor & Grastien 2014).

``rows[y, w]`` holds bit ``x & 63`` of word ``w = x >> 6`` set when padded cell ``(x, y)`` is free;
``cols[x, w]`` is the same for the transposed grid, so vertical scans are row scans of ``cols``. A straight
jump stops at the first cell that is blocked (a dead end) or has a forced neighbour. Those stop cells depend
only on the map, the scan direction and the movement model, so they are precomputed once per map as four
more bitsets (east, west over rows; south, north over columns), and a scan reads one word per 64 cells.
For a scan along line ``L`` in direction ``+1`` the forced cells of the two side lines are, per movement model
(see :mod:`ibjps.search.jumps`):

* no corner cutting: side cell free and the side cell one step *behind* blocked;
* corner cutting: side cell blocked and the side cell one step *ahead* free.

Mirrored for direction ``-1``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

U64 = np.uint64
_ONE = np.uint64(1)
_ZERO = np.uint64(0)
_SH63 = np.uint64(63)
_DEBRUIJN = np.uint64(0x03F79D71B4CB0A89)


def _debruijn_table():
    t = np.zeros(64, dtype=np.int64)
    for i in range(64):
        t[((1 << i) * 0x03F79D71B4CB0A89 & (2**64 - 1)) >> 58] = i
    return t


_CTZ = _debruijn_table()


@njit(cache=True, inline="always")
def ctz(w):
    """Index of the lowest set bit of a non-zero uint64."""
    low = w & (~w + _ONE)
    return _CTZ[np.int64((low * _DEBRUIJN) >> np.uint64(58))]


@njit(cache=True, inline="always")
def msb(w):
    """Index of the highest set bit of a non-zero uint64."""
    n = 0
    if w >= np.uint64(1 << 32):
        w >>= np.uint64(32)
        n += 32
    if w >= np.uint64(1 << 16):
        w >>= np.uint64(16)
        n += 16
    if w >= np.uint64(1 << 8):
        w >>= np.uint64(8)
        n += 8
    if w >= np.uint64(1 << 4):
        w >>= np.uint64(4)
        n += 4
    if w >= np.uint64(1 << 2):
        w >>= np.uint64(2)
        n += 2
    if w >= np.uint64(2):
        n += 1
    return n


def build_bitsets(pas: np.ndarray, hp: int, wp: int) -> tuple[np.ndarray, np.ndarray]:
    """Row and column bitsets of the free cells of a padded grid (one spare zero word at each end of a line,
    so that carries never index out of bounds)."""
    free = pas.reshape(hp, wp).astype(bool)

    def pack(lines: np.ndarray) -> np.ndarray:
        n, m = lines.shape
        nw = (m + 63) // 64
        padded = np.zeros((n, nw * 64), dtype=bool)
        padded[:, :m] = lines
        bits = np.packbits(padded.reshape(n, nw, 64), axis=2, bitorder="little")
        words = bits.view("<u8").reshape(n, nw)
        out = np.zeros((n, nw + 2), dtype=np.uint64)  # word w of a line is stored at index w + 1
        out[:, 1:-1] = words
        return out

    return pack(free), pack(free.T.copy())


@njit(cache=True, inline="always")
def _word(bits, line, w):
    return bits[line, w + 1]


def build_stop_bitsets(pas: np.ndarray, hp: int, wp: int, corner_cut: bool):
    """Per scan direction, the cells where a straight jump stops: blocked, or with a forced neighbour under
    the movement model (module docstring). Returns (east, west) over ``rows`` and (south, north) over
    ``cols``, in the layout of :func:`build_bitsets`; a scan then reads one word per 64 cells."""
    free = pas.reshape(hp, wp).astype(bool)

    def stops(f: np.ndarray, ahead: int) -> np.ndarray:
        # f: lines x positions; ahead: +1 scanning towards larger positions, -1 towards smaller
        pad = np.zeros((f.shape[0] + 2, f.shape[1] + 2), dtype=bool)
        pad[1:-1, 1:-1] = f
        side_lines = (pad[:-2, 1:-1], pad[2:, 1:-1])  # the lines above and below each line
        behind = (pad[:-2, 1 - ahead: pad.shape[1] - 1 - ahead], pad[2:, 1 - ahead: pad.shape[1] - 1 - ahead])
        front = (pad[:-2, 1 + ahead: pad.shape[1] - 1 + ahead], pad[2:, 1 + ahead: pad.shape[1] - 1 + ahead])
        stop = ~f
        for k in range(2):
            if corner_cut:
                stop |= ~side_lines[k] & front[k]
            else:
                stop |= side_lines[k] & ~behind[k]
        return stop

    def pack(lines: np.ndarray) -> np.ndarray:
        n, m = lines.shape
        nw = (m + 63) // 64
        padded = np.ones((n, nw * 64), dtype=bool)  # past the line's end: stop
        padded[:, :m] = lines
        words = np.packbits(padded.reshape(n, nw, 64), axis=2, bitorder="little").view("<u8").reshape(n, nw)
        out = np.full((n, nw + 2), ~np.uint64(0), dtype=np.uint64)
        out[:, 1:-1] = words
        return out

    ft = free.T.copy()
    return pack(stops(free, 1)), pack(stops(free, -1)), pack(stops(ft, 1)), pack(stops(ft, -1))


@njit(cache=True, inline="always")
def scan_stops(stop, free, line, pos, direction):
    """Scan line ``line`` from ``pos`` (exclusive) in ``direction`` (+1/-1) over the stop bitset ``stop`` of
    that direction; ``free`` is the matching free-cell bitset, to tell a dead end from a jump point.

    Returns ``p`` >= 0 when cell ``p`` has a forced neighbour (a jump point), or ``-(p + 1)`` when cell ``p``
    is the first blocked cell (the scan dies before it). The border is blocked, so a scan always ends."""
    w = pos >> 6
    b = pos & 63
    if direction > 0:
        m = _word(stop, line, w) & (~_ZERO << np.uint64(b) << _ONE if b < 63 else _ZERO)
        while m == _ZERO:
            w += 1
            m = _word(stop, line, w)
        p = w * 64 + ctz(m)
    else:
        m = _word(stop, line, w) & ((_ONE << np.uint64(b)) - _ONE)
        while m == _ZERO:
            w -= 1
            m = _word(stop, line, w)
        p = w * 64 + msb(m)
    if (_word(free, line, p >> 6) >> np.uint64(p & 63)) & _ONE:
        return p
    return -(p + 1)
