"""The result of one global planning query (:class:`PlanResult`, built by :mod:`ibjps.planner`).

It sits beside the planner, above ``search`` and ``path``: it reports the search's counters and the
path's measures (length, dense cells, the waypoints before pruning), so it needs both layers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ibjps.path.metrics import dense_cells, path_length


def _frozen_array(a) -> np.ndarray:
    a = np.array(a, dtype=np.int64, copy=True).reshape(-1, 2)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class PlanResult:
    """What a planner found, with the paper's metrics.

    Cells are ``(x, y)`` = (column, row). Lengths are Euclidean along the waypoints: ``length`` in cells,
    ``length_m`` in metres (times the map resolution).
    """

    found: bool
    #: (K, 2) int array of cells, start and goal included (after pruning when ``prune`` was on).
    waypoints: np.ndarray
    length: float
    length_m: float
    #: nodes taken off an open list (both directions for bidirectional searches).
    nodes_expanded: int
    #: pushes onto an open list (new nodes and re-opened ones).
    nodes_generated: int
    #: distinct cells that entered an open list (the jump points for JPS; the paper's "evaluation nodes").
    jump_points: int
    #: interior waypoints where the direction of travel changes.
    turning_points: int
    #: wall time of the compiled search alone (no map loading, no JIT compile, no path extraction).
    search_time_s: float
    algorithm: str
    options: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    #: whether this configuration guarantees the optimal 8-connected length (weighted or first-meeting
    #: searches do not; pruned paths may be shorter than the 8-connected optimum).
    guaranteed_optimal: bool = False
    #: waypoints before pruning (equal to ``waypoints`` when pruning is off).
    raw_waypoints: np.ndarray | None = None
    #: (N, 2) cells that entered an open list, forward then backward (for figures).
    open_cells: np.ndarray | None = None
    start: tuple[int, int] = (0, 0)
    goal: tuple[int, int] = (0, 0)

    def __post_init__(self):
        object.__setattr__(self, "waypoints", _frozen_array(self.waypoints))
        raw = self.waypoints if self.raw_waypoints is None else _frozen_array(self.raw_waypoints)
        object.__setattr__(self, "raw_waypoints", raw)
        if self.open_cells is not None:
            object.__setattr__(self, "open_cells", _frozen_array(self.open_cells))
        object.__setattr__(self, "options", MappingProxyType(dict(self.options)))

    @property
    def raw_length(self) -> float:
        """Length (cells) of the path before pruning."""
        return path_length(self.raw_waypoints)

    def cells(self) -> np.ndarray:
        """The dense cell-by-cell path ((N, 2) int array), start to goal; empty when not found."""
        if not self.found:
            return np.empty((0, 2), dtype=np.int64)
        return dense_cells(self.waypoints)

    def to_dict(self, arrays: bool = True) -> dict:
        """Plain JSON-ready fields (arrays as lists of [x, y]; ``arrays=False`` drops the cell lists; the
        length of an unreachable goal is ``None``)."""
        d = {f: getattr(self, f) for f in self.__dataclass_fields__}
        d["options"] = dict(self.options)
        for key in ("waypoints", "raw_waypoints", "open_cells"):
            if not arrays:
                d.pop(key)
            elif d[key] is not None:
                d[key] = d[key].tolist()
        d["start"] = list(self.start)
        d["goal"] = list(self.goal)
        for key in ("length", "length_m"):  # JSON has no infinity: an unreachable goal's length is null
            if d[key] == float("inf"):
                d[key] = None
        return d
