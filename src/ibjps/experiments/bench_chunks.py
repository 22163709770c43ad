"""The benchmark's unit of work and how it runs in any process: :class:`Query`, :class:`Chunk`, :func:`run_chunk`.

What changes together here is how one query is planned, timed and checked, and what a result :class:`Row`
holds. Both the executors (:mod:`ibjps.experiments.executors`, which decide where chunks run) and the run
itself (:mod:`ibjps.experiments.bench`) use this module; neither imports the other's internals.
"""

from __future__ import annotations

import gc
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, fields

import numpy as np

from ibjps.experiments.peers import make_peers
from ibjps.grid.formats import load_map
from ibjps.grid.gridmap import GridMap
from ibjps.path.validity import check_cells, densify
from ibjps.planner import Planner
from ibjps.search.presets import resolve

__all__ = ["ROW_FIELDS", "TIMING_FIELDS", "Chunk", "ChunkResult", "Query", "Row", "run_chunk", "warm_process"]


@dataclass(frozen=True)
class Query:
    """One scenario to plan: where it comes from, its cells, its optimal length and the allowed error."""

    map_name: str
    scen_file: str
    line: int
    bucket: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    tolerance: float
    #: whether the peers (if any) run this query too (``--peer-limit``)
    with_peers: bool = True


@dataclass(frozen=True)
class Chunk:
    """Queries of one map, the unit of work an executor hands out. ``index`` orders the results."""

    index: int
    map_name: str
    map_path: str
    queries: tuple[Query, ...]
    algorithms: tuple[str, ...]
    peers: tuple[str, ...] = ()
    repeats: int = 1

    @property
    def cost(self) -> float:
        """A rough estimate of the work (sum of optimal lengths), to hand out the big chunks first."""
        return float(sum(q.optimal_length + 1.0 for q in self.queries)) * len(self.algorithms)


@dataclass(frozen=True)
class Row:
    """One (query, planner) result. ``time_s`` is our compiled search (``search_time_s``) or a peer's whole
    query; ``wall_s`` the whole call; both the minimum over the repeats."""

    map: str
    scen_file: str
    scen_line: int
    bucket: int
    start_x: int
    start_y: int
    goal_x: int
    goal_y: int
    optimal_length: float
    #: allowed |length - optimal_length| (see :func:`length_tolerances`)
    tolerance: float
    algorithm: str
    kind: str  # "ours" or "peer"
    optimal_claimed: bool
    found: bool
    length: float
    ratio: float
    valid: bool
    reason: str
    optimal_ok: bool | None
    expansions: int | None
    generated: int | None
    time_s: float
    wall_s: float

    @property
    def problem(self) -> bool:
        """An invalid path, or a wrong length where optimality is guaranteed."""
        return (not self.valid) or self.optimal_ok is False

    def without_timings(self) -> Row:
        """The row with its timings zeroed: what must not depend on the executor."""
        return _replace(self, time_s=0.0, wall_s=0.0)


TIMING_FIELDS = ("time_s", "wall_s")
ROW_FIELDS = tuple(f.name for f in fields(Row))


def _replace(row, **changes):
    d = asdict(row)
    d.update(changes)
    return type(row)(**d)


@dataclass(frozen=True)
class ChunkResult:
    index: int
    rows: tuple[Row, ...]
    pid: int
    elapsed_s: float


# =========================================================================== running (in any process)
class _MapState:
    """What a process keeps per map: the grid, one Planner, the peers' adapters, what has been warmed."""

    def __init__(self, map_path: str):
        self.grid = load_map(map_path)
        self.blocked = np.asarray(self.grid.blocked, dtype=bool)
        self.planner = Planner(self.grid)
        self.peers: dict[str, list] = {}
        self.warm: set[str] = set()

    def peer_adapters(self, name: str) -> list:
        if name not in self.peers:
            self.peers[name] = make_peers(name, self.blocked)
        return self.peers[name]


_MAPS: dict[str, _MapState] = {}


def _map_state(map_path: str) -> _MapState:
    st = _MAPS.get(map_path)
    if st is None:
        st = _MAPS[map_path] = _MapState(map_path)
    return st


def warm_process(algorithms: Sequence[str] = ("jps",)) -> int:
    """Load (or compile) the kernels ``algorithms`` use in this process, on a tiny map; returns the pid.
    Executors call it in every worker before timing."""
    p = Planner(GridMap(np.zeros((3, 4), dtype=bool)), initial_capacity=16)
    for alg in algorithms:
        p.plan((0, 0), (3, 2), alg)
    return os.getpid()


def _ratio(length: float, optimal: float) -> float:
    if not math.isfinite(length):
        return math.nan
    if optimal > 0:
        return length / optimal
    return 1.0 if length == 0 else math.inf


def _row(q: Query, algorithm: str, kind: str, claimed: bool, found: bool, length: float, check, extra) -> Row:
    valid = bool(found and check.valid)
    reason = "no path found" if not found else check.reason
    if found and valid and extra.get("length_mismatch"):
        valid, reason = False, extra["length_mismatch"]
    optimal_ok = (found and abs(length - q.optimal_length) <= q.tolerance) if claimed else None
    return Row(map=q.map_name, scen_file=q.scen_file, scen_line=q.line, bucket=q.bucket, start_x=q.start[0],
               start_y=q.start[1], goal_x=q.goal[0], goal_y=q.goal[1], optimal_length=q.optimal_length,
               tolerance=q.tolerance, algorithm=algorithm, kind=kind, optimal_claimed=bool(claimed), found=bool(found),
               length=float(length), ratio=_ratio(length, q.optimal_length), valid=valid, reason=reason,
               optimal_ok=optimal_ok, expansions=extra.get("expansions"), generated=extra.get("generated"),
               time_s=float(extra["time_s"]), wall_s=float(extra["wall_s"]))


def _all_runs(wps) -> bool:
    d = np.abs(np.diff(np.asarray(wps), axis=0))
    return bool(np.all((d[:, 0] == 0) | (d[:, 1] == 0) | (d[:, 0] == d[:, 1])))


def _plan_ours(st: _MapState, q: Query, algorithm: str, cfg, repeats: int) -> Row:
    best_t = best_w = math.inf
    res = None
    plan = st.planner.run
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = plan(q.start, q.goal, cfg)
        wall = time.perf_counter() - t0
        best_w = min(best_w, wall)
        best_t = min(best_t, res.search_time_s)
    extra = {"expansions": int(res.nodes_expanded), "generated": int(res.nodes_generated), "time_s": best_t,
             "wall_s": best_w}
    if res.found:
        # unpruned waypoints must be joined by 8-direction runs: expanded step by step (a segment that is no
        # such run stays one jump and fails the check); a pruned path with any-angle segments: the exact cell
        # traversal of each segment (slow for many segments: only when some segment is no 8-direction run)
        cells = res.cells() if cfg.prune and not _all_runs(res.waypoints) else densify(res.waypoints)
        check = check_cells(st.blocked, cells, q.start, q.goal, corner_cutting=cfg.corner_cutting)
        if check.valid and not cfg.prune and abs(check.length - res.length) > 1e-9 * max(1.0, res.length):
            extra["length_mismatch"] = (f"reported length {res.length!r} != the path's step length "
                                        f"{check.length!r}")
    else:
        check = None
    length = res.length if res.found else math.inf
    return _row(q, algorithm, "ours", cfg.guaranteed_optimal, res.found, length, check, extra)


def _plan_peer(st: _MapState, q: Query, peer, repeats: int) -> Row:
    ans = None
    best = math.inf
    for _ in range(repeats):
        ans = peer.query(q.start, q.goal)
        best = min(best, ans.wall_s)
    if ans.found:
        check = check_cells(st.blocked, ans.cells, q.start, q.goal)
        length = check.length
    else:
        check, length = None, math.inf
    return _row(q, peer.name, "peer", peer.optimal, ans.found, length, check, {"time_s": best, "wall_s": best})


def run_chunk(chunk: Chunk, on_query: Callable[[int], None] | None = None) -> ChunkResult:
    """Plan every query of ``chunk`` with every algorithm (and peer) in this process. For each query the
    planners run one after the other (interleaved: a load spike hits all of them); untimed warm-ups first."""
    t_start = time.perf_counter()
    st = _map_state(chunk.map_path)
    cfgs = [(alg, resolve(alg)) for alg in chunk.algorithms]
    hardest = max(chunk.queries, key=lambda q: q.optimal_length)
    for alg, cfg in cfgs:  # load the kernels and grow the node pools before anything is timed
        if alg not in st.warm:
            st.planner.run(hardest.start, hardest.goal, cfg)
            st.warm.add(alg)
    peers = [p for name in chunk.peers for p in st.peer_adapters(name)]
    easiest = min(chunk.queries, key=lambda q: q.optimal_length)
    for p in peers:
        if p.name not in st.warm:
            p.query(easiest.start, easiest.goal)
            st.warm.add(p.name)
    rows = []
    gc.collect()
    gc.freeze()
    try:
        for q in chunk.queries:
            for alg, cfg in cfgs:
                rows.append(_plan_ours(st, q, alg, cfg, chunk.repeats))
            if q.with_peers:
                for p in peers:
                    rows.append(_plan_peer(st, q, p, chunk.repeats))
            if on_query is not None:
                on_query(1)
    finally:
        gc.unfreeze()
    return ChunkResult(chunk.index, tuple(rows), os.getpid(), time.perf_counter() - t_start)
