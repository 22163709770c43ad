"""Path length and turning points on paths whose answers are known by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ibjps.path.metrics import dense_cells, length_and_turns, path_length, turning_points


@pytest.mark.parametrize(
    ("wps", "turns", "length"),
    [
        ([[0, 0]], 0, 0.0),
        ([[0, 0], [3, 0]], 0, 3.0),
        ([[0, 0], [1, 1], [2, 2], [5, 2]], 1, 2 * math.sqrt(2) + 3),  # collinear waypoints are not turns
        ([[0, 0], [2, 0], [2, 0], [2, 2]], 1, 4.0),  # a repeated waypoint is ignored
        ([[0, 0], [2, 0], [1, 0]], 1, 3.0),  # a reversal is a turn
        ([[0, 0], [3, 4], [3, 8], [0, 8]], 2, 12.0),
    ],
)
def test_known_paths(wps, turns, length):
    w = np.array(wps, dtype=np.int64)
    assert turning_points(w) == turns
    assert path_length(w) == pytest.approx(length)
    got_len, got_turns = length_and_turns(w)
    assert got_turns == turns and got_len == pytest.approx(length)


def test_dense_cells_steps_are_unit_8_moves():
    cells = dense_cells([[0, 0], [4, 4], [4, 0], [0, 3]])
    steps = np.abs(np.diff(cells, axis=0))
    assert steps.max() == 1 and (steps.sum(axis=1) >= 1).all()
    assert tuple(cells[0]) == (0, 0) and tuple(cells[-1]) == (0, 3)
