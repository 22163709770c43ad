"""The block-based straight scan against a cell-by-cell reference written from the forced-neighbour rules."""

from __future__ import annotations

import numpy as np
import pytest

from ibjps.path.los import padded_passable
from ibjps.search.bitscan import build_bitsets, build_stop_bitsets, ctz, msb, scan_stops


def reference_scan(free, line, pos, direction, corner_cut):
    """Step cell by cell along row ``line`` of the padded bool grid ``free``."""
    x = pos
    while True:
        prev = x
        x += direction
        if not free[line, x]:
            return -(x + 1)
        for side in (-1, 1):
            if corner_cut:
                if not free[line + side, x] and free[line + side, x + direction]:
                    return x
            elif not free[line + side, prev] and free[line + side, x]:
                return x


@pytest.mark.parametrize("value", [1, 2, 3, 1 << 63, (1 << 63) | 5, 12345678901234, (1 << 64) - 1])
def test_bit_tricks(value):
    v = np.uint64(value)
    assert ctz(v) == (value & -value).bit_length() - 1
    assert msb(v) == value.bit_length() - 1


@pytest.mark.parametrize("corner_cut", [False, True])
def test_scan_stops_matches_reference(corner_cut):
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(150):
        h, w = int(rng.integers(1, 10)), int(rng.integers(1, 200))  # widths across several 64-bit words
        blocked = rng.random((h, w)) < rng.choice([0.05, 0.2, 0.5])
        pas = padded_passable(blocked)
        hp, wp = h + 2, w + 2
        rows, cols = build_bitsets(pas, hp, wp)
        east, west, south, north = build_stop_bitsets(pas, hp, wp, corner_cut)
        free = pas.reshape(hp, wp).astype(bool)
        for _ in range(30):
            y, x = int(rng.integers(1, hp - 1)), int(rng.integers(1, wp - 1))
            if not free[y, x]:
                continue
            for direction, stop in ((1, east), (-1, west)):
                assert scan_stops(stop, rows, y, x, direction) == reference_scan(free, y, x, direction, corner_cut)
            for direction, stop in ((1, south), (-1, north)):
                assert scan_stops(stop, cols, x, y, direction) == reference_scan(free.T, x, y, direction,
                                                                                  corner_cut)
            checked += 4
    assert checked > 10000
