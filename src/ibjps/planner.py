"""Global planning: ``Planner`` (a map plus reusable search buffers) and ``plan`` (one-off queries).

A query is: resolve the preset (:mod:`ibjps.search.presets`), run the compiled search
(:mod:`ibjps.search.engine`), extract the waypoints, and prune them when asked (:mod:`ibjps.path.prune`).
"""

from __future__ import annotations

import time

import numpy as np

from ibjps.grid.gridmap import GridMap
from ibjps.path.los import padded_passable
from ibjps.path.metrics import length_and_turns
from ibjps.path.prune import prune_padded
from ibjps.result import PlanResult
from ibjps.search import engine
from ibjps.search.bitscan import build_bitsets, build_stop_bitsets
from ibjps.search.presets import SearchConfig, resolve
from ibjps.search.state import (
    C_EXPANDED,
    C_GENERATED,
    C_HEAP,
    C_POOL,
    S_CNT,
    STATUS_POOL_FULL,
    STATUS_STATE_TOO_NARROW,
    grow_pool,
    new_state,
    pool_shape,
    state_nbytes,
)

_POLICY_CODES = {"neighbours": engine.POLICY_NEIGHBOURS, "jumps": engine.POLICY_JUMPS}


class Planner:
    """Holds a map and the search buffers so that repeated queries on it do not reallocate.

    Starting a query costs O(1) (per-cell state is stamped with a query counter); the node pools grow on
    demand. A Planner is not thread-safe: use one per thread or process.
    """

    def __init__(self, grid: GridMap, initial_capacity: int = 4096):
        if not isinstance(grid, GridMap):
            raise TypeError(f"Planner needs a GridMap, got {type(grid).__name__}")
        self.grid = grid
        self._Wp = grid.width + 2
        self._pas = padded_passable(grid.blocked)
        self._models = {}  # corner_cutting -> the map as the kernels read it (built on first use)
        n_pad = self._pas.size
        self._S = new_state(n_pad, max(16, min(int(initial_capacity), n_pad)))

    # ------------------------------------------------------------------ memory
    def search_state_bytes(self) -> dict:
        """Bytes held for searching: per-cell state, node pools, and the padded passability grid."""
        per_cell, pools = state_nbytes(self._S)
        grid_bytes = int(self._pas.nbytes) + sum(int(a.nbytes) for m in self._models.values() for a in m[1:])
        return {"per_cell_state": per_cell, "node_pools": pools, "grid": grid_bytes,
                "cells": self.grid.n_cells}

    def _model(self, corner_cutting: bool):
        """(passable, free-row and free-column bitsets, stop bitsets E/W/S/N) for the movement model."""
        m = self._models.get(corner_cutting)
        if m is None:
            hp = self.grid.height + 2
            rows, cols = build_bitsets(self._pas, hp, self._Wp)
            m = (self._pas, rows, cols, *build_stop_bitsets(self._pas, hp, self._Wp, corner_cutting))
            self._models[corner_cutting] = m
        return m

    def _grow(self, directions: int, after_full: bool = True):
        """Grow what the last query filled (x4: a query that outgrows its pool is run again, so few, large
        steps), and give a bidirectional query its second row and its per-cell backward references (a
        Planner that only ever runs one-directional searches keeps 8 bytes per cell, not 12). (The
        counters, query stamp included, are kept: resetting the stamp would make old per-cell records look
        current.)"""
        ndir, cap, hcap = pool_shape(self._S)
        cnt = self._S[S_CNT]
        if after_full and any(cnt[C_POOL + d] >= cap for d in range(ndir)):
            cap = min(cap * 4, self._pas.size)
        if after_full and any(cnt[C_HEAP + d] >= hcap for d in range(ndir)):
            hcap *= 4  # duplicates of lazy deletion: may exceed the cell count
        self._S = grow_pool(self._S, cap, hcap, max(ndir, directions))

    # ------------------------------------------------------------------ queries
    def plan(self, start, goal, algorithm: str = "ibjps", *, heuristic=None, weight=None, prune=None,
             corner_cutting=None, meet=None, bidirectional=None) -> PlanResult:
        """Plan from ``start`` to ``goal`` (cells ``(x, y)``); see :mod:`ibjps.search.presets`.

        Raises :class:`ibjps.CellError` (a ``ValueError``) when start or goal is off the map or blocked;
        an unreachable goal is ``found=False``.
        """
        cfg = resolve(algorithm, heuristic=heuristic, weight=weight, prune=prune,
                      corner_cutting=corner_cutting, meet=meet, bidirectional=bidirectional)
        start = self.grid.check_cell(start, "start")
        goal = self.grid.check_cell(goal, "goal")
        return self.run(start, goal, cfg)

    def run(self, start: tuple[int, int], goal: tuple[int, int], cfg: SearchConfig) -> PlanResult:
        """Run a resolved configuration between checked cells."""
        Wp = self._Wp
        s_idx = (start[1] + 1) * Wp + start[0] + 1
        g_idx = (goal[1] + 1) * Wp + goal[0] + 1
        if s_idx == g_idx:
            return self._result(cfg, start, goal, np.array([start], dtype=np.int64),
                                True, 0, 0, 1, 0.0, np.array([start]))
        hk, wmode, wconst = cfg.kernel_args()
        policy = _POLICY_CODES[cfg.policy]
        _warm_up()
        model = self._model(cfg.corner_cutting)
        directions = 2 if cfg.bidirectional else 1
        if pool_shape(self._S)[0] < directions:
            self._grow(directions, after_full=False)
        elapsed = 0.0
        while True:  # a query that outgrows the node pool is run again with a bigger one; all runs count
            t0 = time.perf_counter()
            status = engine.search(self._S, model, Wp, s_idx, g_idx, policy, cfg.bidirectional,
                                   cfg.meet == "first", cfg.corner_cutting, hk, wmode, wconst)
            elapsed += time.perf_counter() - t0
            if status != STATUS_POOL_FULL:
                break
            self._grow(directions)
        if status == STATUS_STATE_TOO_NARROW:  # the line above the loop prevents it: a bug if seen
            raise RuntimeError("internal error: a bidirectional search ran on one-directional search state")
        cnt = self._S[S_CNT]
        path_idx, open_idx, n_jump = engine.collect(self._S, Wp)
        found = path_idx.size > 0
        wps = _cells_of(path_idx, Wp)
        open_cells = _cells_of(open_idx, Wp)
        return self._result(cfg, start, goal, wps, found,
                            int(cnt[C_EXPANDED] + cnt[C_EXPANDED + 1]),
                            int(cnt[C_GENERATED] + cnt[C_GENERATED + 1]),
                            int(n_jump), elapsed, open_cells)

    def _result(self, cfg, start, goal, raw, found, expanded, generated, jump_points, elapsed, open_cells):
        wps = raw
        if found and cfg.prune:
            wps = prune_padded(self._pas, self._Wp, np.ascontiguousarray(raw, dtype=np.int64))
        length, turns = length_and_turns(wps) if found else (float("inf"), 0)
        return PlanResult(
            found=found, waypoints=wps, length=length, length_m=length * self.grid.resolution,
            nodes_expanded=expanded, nodes_generated=generated, jump_points=jump_points,
            turning_points=turns, search_time_s=elapsed,
            algorithm=cfg.name, options=cfg.options(), guaranteed_optimal=cfg.guaranteed_optimal,
            raw_waypoints=raw, open_cells=open_cells, start=tuple(start), goal=tuple(goal),
        )


def _cells_of(idx: np.ndarray, Wp: int) -> np.ndarray:
    """(N, 2) map cells (x, y) of padded indices."""
    out = np.empty((idx.size, 2), dtype=np.int64)
    np.divmod(idx, Wp, out=(out[:, 1], out[:, 0]))
    out -= 1
    return out


_WARM = False


def _warm_up() -> None:
    """Load (or compile) the kernels once per process on a 1x3 map, so that ``search_time_s`` of the first
    real query measures the search, not numba loading machine code from its cache."""
    global _WARM
    if _WARM:
        return
    _WARM = True
    tiny = Planner(GridMap(np.zeros((1, 3), dtype=bool)), initial_capacity=16)
    tiny.run((0, 0), (2, 0), resolve("jps"))


def plan(grid: GridMap, start, goal, algorithm: str = "ibjps", **options) -> PlanResult:
    """Plan one query on ``grid`` (see :meth:`Planner.plan`). For many queries on one map, keep a
    :class:`Planner`: it reuses its buffers."""
    return Planner(grid).plan(start, goal, algorithm, **options)
