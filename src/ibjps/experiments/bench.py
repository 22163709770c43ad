"""The MovingAI benchmark runner behind ``ibjps bench``: select scenarios, plan them, check every answer, report.

A run is a :class:`BenchSpec` (inputs, filters, algorithms, peers, repeats, executor). :func:`prepare` reads
the ``.map.scen`` files, applies the filters, checks every query against its map and cuts the work into
:class:`Chunk` s, each holding queries of one map only; :func:`run_chunk` plans one chunk in the current
process (one cached :class:`~ibjps.Planner` per map and process, so a worker loads a map once); the
executors (:mod:`ibjps.experiments.executors`: in-process, local processes, a Dask cluster) only decide where
chunks run. :func:`run` puts it together and returns a :class:`BenchResult`, whose rows are the same whatever
the executor (timings aside).

Every answer is checked:

* **valid**: the dense cell path (``PlanResult.cells()``; a peer's path) passes
  :func:`ibjps.path.validity.check_cells` (right endpoints, free on-map cells, 8-neighbour steps, no corner
  cutting); for our unpruned planners the reported length must also equal the path's step-by-step length.
* **optimal_ok** (only where the configuration guarantees optimality, ``SearchConfig.guaranteed_optimal``;
  ``None`` otherwise): the length equals the scenario's optimal length within :func:`length_tolerances`.
  Weighted planners get their length ratio to the optimum instead.

A row of our planners that is invalid or not optimal where it must be is a *problem*: it is listed with map,
scenario file and line and both lengths, and ``ibjps bench`` exits with 1. Peers are judged the same way but
their problems are reported, not counted against us.
"""

from __future__ import annotations

import errno
import gc
import math
import os
import platform
import time
import zlib
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from ibjps.grid.formats import load_map
from ibjps.grid.formats.scenarios import load_scenarios, validate_scenarios
from ibjps.path.validity import check_cells, densify
from ibjps.search.presets import resolve

SQRT2 = math.sqrt(2.0)
#: the relative tolerance every length comparison allows at least
REL_TOL = 1e-6
#: the error of the sqrt(2) the MovingAI generators summed with (float32), per diagonal move
_GEN_SQRT2_ERR = abs(float(np.float32(SQRT2)) - SQRT2)

OUTPUT_FILES = ("bench.csv", "bench.json", "summary.md", "time_vs_length.png", "speedup.png")


class BenchError(ValueError):
    """Bad benchmark input (no scenario file, bad filter, ...): a user error."""


# =========================================================================== data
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
class MapJob:
    """The selected queries of one ``.scen`` file and the map they are on."""

    map_name: str
    map_path: str
    scen_file: str
    queries: tuple[Query, ...]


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


@dataclass(frozen=True)
class BenchSpec:
    """What to run. ``workers=0`` and no ``scheduler``: in this process."""

    inputs: tuple[str, ...]
    algorithms: tuple[str, ...] = ("jps",)
    buckets: tuple[tuple[int, int], ...] | None = None
    limit: int | None = None
    seed: int | None = None
    repeats: int = 1
    peers: tuple[str, ...] = ()
    peer_limit: int | None = None
    workers: int = 0
    scheduler: str | None = None
    chunk_size: int | None = None


@dataclass(frozen=True)
class BenchResult:
    spec: BenchSpec
    rows: tuple[Row, ...]
    meta: dict = field(default_factory=dict)

    @property
    def problems(self) -> list[Row]:
        """Our rows that are invalid or not optimal where they must be (these make the exit code 1)."""
        return [r for r in self.rows if r.kind == "ours" and r.problem]

    @property
    def peer_problems(self) -> list[Row]:
        return [r for r in self.rows if r.kind == "peer" and r.problem]

    def summary(self) -> list[dict]:
        return summarise(self.rows)


# =========================================================================== input and filters
def find_scenario_files(inputs: Iterable) -> list[Path]:
    """The ``.scen`` files named by ``inputs`` (files, or directories searched recursively), sorted per
    input, without duplicates."""
    out, seen = [], set()
    inputs = list(inputs)
    if not inputs:
        raise BenchError("no input: give .map.scen files or directories holding them")
    for item in inputs:
        p = Path(item)
        if not p.exists():
            raise FileNotFoundError(errno.ENOENT, "no such file or directory", str(p))
        found = sorted(q for q in p.rglob("*.scen") if q.is_file()) if p.is_dir() else [p]
        if p.is_dir() and not found:
            raise BenchError(f"{p}: no .scen file in this directory or below")
        for q in found:
            key = q.resolve()
            if key not in seen:
                seen.add(key)
                out.append(q)
    return out


def parse_buckets(text: str | None) -> tuple[tuple[int, int], ...] | None:
    """``"0-10,15,20-"`` -> ((0, 10), (15, 15), (20, inf-ish)); ``None``/empty -> no filter."""
    if text is None or not text.strip():
        return None
    ranges = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                lo, _, hi = part.partition("-")
                a = int(lo) if lo.strip() else 0
                b = int(hi) if hi.strip() else 2**62
            else:
                a = b = int(part)
        except ValueError:
            raise BenchError(f"bad bucket range {part!r} in {text!r}: use N, A-B, A- or -B "
                             "(comma separated, integers)") from None
        if a < 0 or b < a:
            raise BenchError(f"bad bucket range {part!r} in {text!r}: need 0 <= A <= B")
        ranges.append((a, b))
    return tuple(ranges)


def length_tolerances(scen_path) -> dict[int, float]:
    """Line -> allowed |length - optimal| for a ``.scen`` file, from how its lengths are printed.

    The MovingAI files print ``%g`` (6 significant digits; most families), ``%.8f`` (street) or ``%.2f``
    (bg512), from lengths summed with an inexact sqrt(2) (``float32`` in most generators). So a length may be
    off by half a unit of the last printed digit plus that constant's error on every possible diagonal move
    (``length / sqrt 2``), plus 1e-9 for our own sums; never less than :data:`REL_TOL` relative. A file whose
    lengths all have the same number of decimals is read as fixed-point with that many, otherwise as ``%g``.
    """
    texts = {}
    lines = Path(scen_path).read_text().splitlines()
    for i, line in enumerate(lines[1:], start=2):
        words = line.split()
        if len(words) >= 9:
            texts[i] = words[8]
    decimals = {len(t.partition(".")[2]) if "e" not in t.lower() else -1 for t in texts.values()}
    fixed = len(decimals) == 1 and min(decimals) > 0
    out = {}
    for i, t in texts.items():
        v = abs(float(t))
        if fixed:
            half = 0.5 * 10.0 ** -min(decimals)
        else:
            half = 0.5 * 10.0 ** (math.floor(math.log10(v)) - 5) if v > 0 else 0.0
        out[i] = max(half + v / SQRT2 * _GEN_SQRT2_ERR + 1e-9, REL_TOL * v)
    return out


def _rng_for(seed: int, name: str) -> np.random.Generator:
    return np.random.default_rng([int(seed), zlib.crc32(name.encode())])


def _pick(items: list, limit: int | None, seed: int | None, name: str) -> list:
    """At most ``limit`` of ``items`` (ordered by bucket, line): spread evenly over them, or a seeded random
    sample; returned in file order."""
    if limit is None or limit >= len(items):
        return items
    if limit <= 0:
        return []
    if seed is None:
        idx = np.unique(np.linspace(0, len(items) - 1, limit).round().astype(int))
    else:
        idx = np.sort(_rng_for(seed, name).choice(len(items), size=limit, replace=False))
    return [items[int(i)] for i in idx]


def _map_file(scen) -> Path:
    path = scen.map_path()
    if not path.exists():
        raise FileNotFoundError(errno.ENOENT, f"map file not found (referenced by the scenario file {scen.path})",
                                str(path))
    return path


def select(spec: BenchSpec) -> list[MapJob]:
    """Read, filter and check the scenarios of ``spec`` (one :class:`MapJob` per ``.scen`` file)."""
    if spec.limit is not None and spec.limit < 1:
        raise BenchError(f"--limit must be at least 1, got {spec.limit}")
    if spec.seed is not None and spec.limit is None:
        raise BenchError("--seed draws a random sample of --limit queries per map: give --limit too")
    if spec.peer_limit is not None and spec.peer_limit < 0:
        raise BenchError(f"--peer-limit must be >= 0, got {spec.peer_limit}")
    jobs = []
    for scen_path in find_scenario_files(spec.inputs):
        scen = load_scenarios(scen_path)
        map_path = _map_file(scen)
        grid = load_map(map_path)
        validate_scenarios(scen, grid)
        items = sorted(scen, key=lambda sc: (sc.bucket, sc.line))
        if spec.buckets is not None:
            items = [sc for sc in items if any(a <= sc.bucket <= b for a, b in spec.buckets)]
        items = _pick(items, spec.limit, spec.seed, map_path.stem)
        items.sort(key=lambda sc: sc.line)
        peer_lines = {sc.line for sc in _pick(sorted(items, key=lambda sc: (sc.bucket, sc.line)),
                                             spec.peer_limit, None, map_path.stem)}
        tol = length_tolerances(scen_path)
        name = map_path.name.removesuffix(".map")
        queries = tuple(
            Query(map_name=name, scen_file=str(scen_path), line=sc.line, bucket=sc.bucket, start=tuple(sc.start),
                  goal=tuple(sc.goal), optimal_length=float(sc.optimal_length),
                  tolerance=tol.get(sc.line, REL_TOL * sc.optimal_length + 1e-9), with_peers=sc.line in peer_lines)
            for sc in items)
        if queries:
            jobs.append(MapJob(name, str(map_path), str(scen_path), queries))
    if not jobs:
        raise BenchError("no scenario is left after the filters (check --buckets and --limit)")
    return jobs


def check_algorithms(names: Sequence[str]) -> tuple[str, ...]:
    """The algorithm names, each checked with :func:`ibjps.search.presets.resolve` (``ValueError`` if
    unknown), duplicates dropped."""
    out = []
    for name in names:
        name = name.strip()
        if not name:
            continue
        resolve(name)
        if name not in out:
            out.append(name)
    if not out:
        raise BenchError("no algorithm given")
    return tuple(out)


def make_chunks(jobs: Sequence[MapJob], spec: BenchSpec) -> list[Chunk]:
    """Cut the jobs into chunks of one map each: a map's queries are split into equal parts of at most
    ``chunk_size`` (default: about 16 chunks per worker over the whole run, at least 25 queries each)."""
    total = sum(len(j.queries) for j in jobs)
    size = spec.chunk_size
    if size is None:
        parallel = max(1, spec.workers) if spec.scheduler is None else max(2, spec.workers)
        size = total if (spec.workers == 0 and spec.scheduler is None) else max(25, math.ceil(total / (16 * parallel)))
    if size < 1:
        raise BenchError(f"chunk size must be at least 1, got {size}")
    chunks = []
    for job in jobs:
        n = len(job.queries)
        parts = max(1, math.ceil(n / size))
        for k in range(parts):
            qs = job.queries[k * n // parts:(k + 1) * n // parts]
            if qs:
                chunks.append(Chunk(len(chunks), job.map_name, job.map_path, qs, spec.algorithms, spec.peers,
                                    spec.repeats))
    return chunks


def prepare(spec: BenchSpec) -> list[Chunk]:
    """Check ``spec`` and everything it names, and return the chunks of work (no planning yet)."""
    from ibjps.experiments.peers import check_peers

    check_algorithms(spec.algorithms)
    check_peers(spec.peers)
    if spec.repeats < 1:
        raise BenchError(f"--repeats must be at least 1, got {spec.repeats}")
    if spec.workers < 0:
        raise BenchError(f"--workers must be >= 0, got {spec.workers}")
    if spec.workers and spec.scheduler:
        raise BenchError("give either --workers (local processes) or --scheduler (a Dask cluster), not both")
    return make_chunks(select(spec), spec)


# =========================================================================== running (in any process)
class _MapState:
    """What a process keeps per map: the grid, one Planner, the peers' adapters, what has been warmed."""

    def __init__(self, map_path: str):
        from ibjps.planner import Planner

        self.grid = load_map(map_path)
        self.blocked = np.asarray(self.grid.blocked, dtype=bool)
        self.planner = Planner(self.grid)
        self.peers: dict[str, list] = {}
        self.warm: set[str] = set()

    def peer_adapters(self, name: str) -> list:
        if name not in self.peers:
            from ibjps.experiments.peers import make_peers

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
    from ibjps.grid.gridmap import GridMap
    from ibjps.planner import Planner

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


# =========================================================================== the whole run
def machine_info() -> dict:
    """CPU, core count, versions and load average: what a reader needs to judge the times."""
    import numba

    from ibjps._version import __version__

    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"platform": platform.platform(), "cpu": cpu, "cpu_count": os.cpu_count(),
            "python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__,
            "ibjps": __version__,
            "loadavg_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}


def run(spec: BenchSpec, progress: bool = False) -> BenchResult:
    """Run ``spec`` on its executor and return every row, in a fixed order (map, query, planner)."""
    from ibjps.experiments import executors

    chunks = prepare(spec)
    meta = machine_info()
    n_queries = sum(len(c.queries) for c in chunks)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_queries, unit="query", desc="ibjps bench", file=None, dynamic_ncols=True,
                   mininterval=0.5)
    t0 = time.perf_counter()
    try:
        results = executors.execute(chunks, workers=spec.workers, scheduler=spec.scheduler,
                                    on_queries=bar.update if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    elapsed = time.perf_counter() - t0
    results.sort(key=lambda r: r.index)
    rows = tuple(row for r in results for row in r.rows)
    meta.update(
        executor=executors.describe(spec.workers, spec.scheduler), chunks=len(chunks),
        worker_pids=sorted({r.pid for r in results}), queries=n_queries, runs=len(rows), elapsed_s=elapsed,
        queries_per_s=n_queries / elapsed if elapsed > 0 else math.nan,
        loadavg_end=list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        maps=len({c.map_path for c in chunks}), algorithms=list(spec.algorithms), peers=list(spec.peers),
        repeats=spec.repeats)
    return BenchResult(spec, rows, meta)


# =========================================================================== summaries
def _stats(values) -> dict:
    v = np.asarray(values, dtype=float)
    if v.size == 0:
        return {"mean": math.nan, "median": math.nan, "p95": math.nan}
    return {"mean": float(v.mean()), "median": float(np.median(v)), "p95": float(np.percentile(v, 95))}


def summarise(rows: Sequence[Row]) -> list[dict]:
    """One dict per (map, planner), in the order they first appear, then one per planner over all maps
    (``map`` = ``"(all)"``)."""
    groups: dict[tuple[str, str], list[Row]] = {}
    for r in rows:
        groups.setdefault((r.map, r.algorithm), []).append(r)
    algs = list(dict.fromkeys(r.algorithm for r in rows))
    for alg in algs:
        groups[("(all)", alg)] = [r for r in rows if r.algorithm == alg]
    out = []
    for (map_name, alg), rs in groups.items():
        found = [r for r in rs if r.found]
        ratios = [r.ratio for r in found if math.isfinite(r.ratio)]
        t = _stats([r.time_s for r in rs])
        exp = [r.expansions for r in rs if r.expansions is not None]
        out.append({
            "map": map_name, "algorithm": alg, "kind": rs[0].kind, "optimal_claimed": rs[0].optimal_claimed,
            "queries": len(rs), "found": len(found), "valid": sum(r.valid for r in rs),
            "mismatches": sum(r.optimal_ok is False for r in rs) if rs[0].optimal_claimed else None,
            "time_mean_s": t["mean"], "time_median_s": t["median"], "time_p95_s": t["p95"],
            "wall_mean_s": _stats([r.wall_s for r in rs])["mean"],
            "expansions_mean": float(np.mean(exp)) if exp else math.nan,
            "ratio_mean": float(np.mean(ratios)) if ratios else math.nan,
            "ratio_max": float(np.max(ratios)) if ratios else math.nan,
            "ratio_min": float(np.min(ratios)) if ratios else math.nan,
        })
    return out


def _baseline(rows: Sequence[Row], baseline: str | None) -> str | None:
    algs = list(dict.fromkeys(r.algorithm for r in rows if r.kind == "ours"))
    if not algs:
        return None
    if baseline is not None:
        return baseline
    return next((a for a in algs if resolve(a).name == "astar"), algs[0])  # "a*" is astar too


def speedup_pairs(rows: Sequence[Row], baseline: str | None = None) -> tuple[str | None, dict]:
    """(baseline, planner -> list of (map, optimal length, baseline time, planner time) over the queries both
    ran). Like is compared with like: our planners by search time (``time_s``), a peer against the
    baseline's whole ``plan`` call (``wall_s``), since a peer's time is its whole call."""
    baseline = _baseline(rows, baseline)
    if baseline is None:
        return None, {}
    base = {(r.scen_file, r.scen_line): r for r in rows if r.algorithm == baseline}
    out: dict[str, list] = {}
    for r in rows:
        b = base.get((r.scen_file, r.scen_line))
        if r.algorithm == baseline or b is None:
            continue
        tb = b.time_s if r.kind == "ours" else b.wall_s
        out.setdefault(r.algorithm, []).append((r.map, r.optimal_length, tb, r.time_s))
    return baseline, out


def speedups(rows: Sequence[Row], baseline: str | None = None) -> tuple[str | None, list[dict]]:
    """(baseline, per map and planner: mean baseline time / mean planner time over their common queries; see
    :func:`speedup_pairs`). The baseline is ``astar`` if it ran, else our first planner."""
    baseline, pairs = speedup_pairs(rows, baseline)
    out = []
    for map_name in dict.fromkeys(r.map for r in rows):
        for alg, ps in pairs.items():
            sel = [(tb, ta) for m, _, tb, ta in ps if m == map_name]
            if not sel:
                continue
            tb = float(np.mean([x[0] for x in sel]))
            ta = float(np.mean([x[1] for x in sel]))
            out.append({"map": map_name, "algorithm": alg, "queries": len(sel),
                        "speedup": tb / ta if ta > 0 else math.inf})
    return baseline, out


# =========================================================================== formatting
def _num(x, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if x == 0:
        return "0"
    mag = math.floor(math.log10(abs(x)))
    return f"{x:,.{max(0, digits - 1 - mag)}f}"


def _us(seconds) -> str:
    return "-" if seconds is None or not math.isfinite(seconds) else _num(seconds * 1e6)


def _table(header: list[str], rows: list[list], align: str) -> list[str]:
    sep = ["---:" if a == "r" else "---" for a in align]
    return (["| " + " | ".join(header) + " |", "|" + "|".join(sep) + "|"]
            + ["| " + " | ".join(str(c) for c in r) + " |" for r in rows])


def describe_problem(r: Row) -> str:
    """One line naming a problem row: map, scenario file and line, both lengths, why."""
    where = f"{r.map} ({r.scen_file}:{r.scen_line}) {r.algorithm}: ({r.start_x}, {r.start_y}) -> " \
            f"({r.goal_x}, {r.goal_y})"
    length = "no path" if not r.found else f"{r.length:.6f}"
    what = []
    if r.optimal_ok is False:
        what.append(f"length {length} != optimal {r.optimal_length:.6f} (tolerance {r.tolerance:.2g})")
    if not r.valid:
        what.append(f"invalid path: {r.reason}")
    return f"{where}: {'; '.join(what)}"


def markdown(result: BenchResult, max_problems: int = 50) -> str:
    """The Markdown summary: run facts, one row per map and planner, speed-ups, problems."""
    m = result.meta
    lines = ["# ibjps bench", ""]
    if m:
        la, le = m.get("loadavg_start"), m.get("loadavg_end")
        lines += [
            f"- machine: {m.get('platform')}; CPU {m.get('cpu')}; {m.get('cpu_count')} logical CPUs; "
            f"python {m.get('python')}, numpy {m.get('numpy')}, numba {m.get('numba')}, ibjps {m.get('ibjps')}",
            f"- executor: {m.get('executor')}; {m.get('chunks')} chunks over {m.get('maps')} maps; "
            f"repeats {m.get('repeats')} (minimum kept)",
            f"- {m.get('queries')} queries, {m.get('runs')} planner runs in {m.get('elapsed_s', 0):.1f} s "
            f"({_num(m.get('queries_per_s'))} queries/s)",
        ]
        if la:
            lines.append(f"- load average (1/5/15 min) at start {la[0]:.2f}/{la[1]:.2f}/{la[2]:.2f}"
                         + (f", at end {le[0]:.2f}/{le[1]:.2f}/{le[2]:.2f}" if le else ""))
        lines += ["- times: ours = the compiled search (`search_time_s`), peers = the whole library call; "
                  "absolute times are noisy, compare planners within one run", ""]
    rows = []
    for s in result.summary():
        if s["optimal_claimed"]:
            quality = f"{s['mismatches']} mismatches"
        else:
            quality = "-"
        rows.append([s["map"], s["algorithm"] + (" (peer)" if s["kind"] == "peer" else ""), s["queries"],
                     _us(s["time_mean_s"]), _us(s["time_median_s"]), _us(s["time_p95_s"]),
                     _num(s["expansions_mean"]), f"{s['valid']}/{s['queries']}", quality,
                     _num(s["ratio_mean"], 4), _num(s["ratio_max"], 4)])
    lines += ["## Per map and planner", "",
              "valid = the path passes the independent check (free cells, 8-neighbour steps, no corner cutting); "
              "mismatches = length off the scenario's optimum, for the planners that guarantee optimality; "
              "ratio = length / optimal length (weighted and pruned planners: not optimal by design, pruned ones "
              "may be shorter than the 8-connected optimum).", ""]
    lines += _table(["map", "planner", "queries", "mean µs", "median µs", "p95 µs", "mean expansions", "valid",
                     "optimal length", "ratio mean", "ratio max"], rows, "llrrrrrrlrr")
    baseline, sp = speedups(result.rows)
    if sp:
        lines += ["", f"## Speed-up over {baseline}", "",
                  f"Mean {baseline} time / mean planner time over the queries both ran (> 1 = faster than "
                  f"{baseline}); our planners by search time, peers against {baseline}'s whole `plan` call.", ""]
        lines += _table(["map", "planner", "queries", "speed-up"],
                        [[s["map"], s["algorithm"], s["queries"], _num(s["speedup"])] for s in sp], "llrr")
    probs = result.problems
    lines += ["", "## Problems", ""]
    if not probs:
        lines.append("None: every path of our planners is valid, and every optimal planner's length matches.")
    else:
        lines.append(f"{len(probs)} of our rows are invalid or not optimal where they must be:")
        lines.append("")
        lines += [f"- {describe_problem(r)}" for r in probs[:max_problems]]
        if len(probs) > max_problems:
            lines.append(f"- ... and {len(probs) - max_problems} more (see bench.csv)")
    pp = result.peer_problems
    if pp:
        lines += ["", f"Peers: {len(pp)} rows invalid under our movement model or off the optimum "
                      "(reported, not counted as our problems); by peer: "
                  + ", ".join(f"{a} {sum(r.algorithm == a for r in pp)}" for a in dict.fromkeys(r.algorithm
                                                                                             for r in pp))]
    return "\n".join(lines) + "\n"


# =========================================================================== files
def output_paths(out_dir) -> list[Path]:
    return [Path(out_dir) / name for name in OUTPUT_FILES]


def check_outputs_free(out_dir, overwrite: bool = False) -> None:
    """Raise ``FileExistsError`` if a result file is already in ``out_dir`` (unless ``overwrite``)."""
    if overwrite:
        return
    for p in output_paths(out_dir):
        if p.exists():
            raise FileExistsError(errno.EEXIST, "already exists (pass --overwrite to replace the results)", str(p))


def _json_value(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _json_value(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_json_value(x) for x in v]
    if isinstance(v, np.integer | np.floating | np.bool_):
        return _json_value(v.item())
    return v


def _csv_value(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else repr(v)
    return v


def write_outputs(result: BenchResult, out_dir, overwrite: bool = False, plots: bool = True) -> list[Path]:
    """Write ``bench.csv``, ``bench.json``, ``summary.md`` and (``plots``) the two PNGs; returns the paths."""
    import csv
    import json

    out_dir = Path(out_dir)
    check_outputs_free(out_dir, overwrite)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = output_paths(out_dir)
    with open(paths[0], "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(ROW_FIELDS)
        for r in result.rows:
            w.writerow([_csv_value(getattr(r, k)) for k in ROW_FIELDS])
    baseline, sp = speedups(result.rows)
    doc = {"meta": result.meta, "spec": asdict(result.spec), "summary": result.summary(),
           "speedup_baseline": baseline, "speedups": sp,
           "problems": [describe_problem(r) for r in result.problems],
           "rows": [asdict(r) for r in result.rows]}
    paths[1].write_text(json.dumps(_json_value(doc), indent=1, allow_nan=False) + "\n")
    paths[2].write_text(markdown(result))
    written = paths[:3]
    if plots and result.rows:
        from ibjps.viz.bench import save_speedup_png, save_time_vs_length_png

        series = {}
        for r in result.rows:
            series.setdefault(r.algorithm, ([], []))
            series[r.algorithm][0].append(r.optimal_length)
            series[r.algorithm][1].append(r.time_s)
        title = ("time vs optimal length (ours: compiled search; peers: whole call)"
                 if any(r.kind == "peer" for r in result.rows) else None)
        written.append(save_time_vs_length_png({a: (np.array(x), np.array(t)) for a, (x, t) in series.items()},
                                               paths[3], title=title))
        _, pairs = speedup_pairs(result.rows, baseline)
        if pairs:
            ratios = {a: (np.array([p[1] for p in ps]), np.array([p[2] / p[3] if p[3] > 0 else np.nan for p in ps]))
                      for a, ps in pairs.items()}
            written.append(save_speedup_png(ratios, baseline, paths[4]))
        elif overwrite and paths[4].exists():
            paths[4].unlink()  # a stale plot of an earlier run must not pass for this one's
    return written
