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

The parts live beside this module, split by what changes together: :mod:`~ibjps.experiments.bench_select`
(spec, filters, tolerances, chunking), :mod:`~ibjps.experiments.bench_chunks` (query, chunk, row, planning and
checking one chunk), :mod:`~ibjps.experiments.bench_stats` (statistics and the Markdown tables) and
:mod:`~ibjps.experiments.bench_output` (files and plots). This module runs the whole thing and re-exports
their public names, so ``from ibjps.experiments import bench; bench.run(...)`` is the one entry point.
"""

from __future__ import annotations

import math
import os
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

import numba
import numpy as np

from ibjps._version import __version__
from ibjps.experiments import executors
from ibjps.experiments.bench_chunks import (
    ROW_FIELDS,
    TIMING_FIELDS,
    Chunk,
    ChunkResult,
    Query,
    Row,
    run_chunk,
    warm_process,
)
from ibjps.experiments.bench_output import OUTPUT_FILES, check_outputs_free, output_paths, write_outputs
from ibjps.experiments.bench_select import (
    REL_TOL,
    BenchError,
    BenchSpec,
    MapJob,
    check_algorithms,
    find_scenario_files,
    length_tolerances,
    make_chunks,
    parse_buckets,
    prepare,
    select,
)
from ibjps.experiments.bench_stats import describe_problem, markdown, speedup_pairs, speedups, summarise

__all__ = [
    "OUTPUT_FILES", "REL_TOL", "ROW_FIELDS", "TIMING_FIELDS", "BenchError", "BenchResult", "BenchSpec", "Chunk",
    "ChunkResult", "MapJob", "Query", "Row", "check_algorithms", "check_outputs_free", "describe_problem",
    "find_scenario_files", "length_tolerances", "machine_info", "make_chunks", "markdown", "output_paths",
    "parse_buckets", "prepare", "run", "run_chunk", "select", "speedup_pairs", "speedups", "summarise",
    "warm_process", "write_outputs",
]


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


# =========================================================================== the whole run
def machine_info() -> dict:
    """CPU, core count, versions and load average: what a reader needs to judge the times."""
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
    chunks = prepare(spec)
    meta = machine_info()
    n_queries = sum(len(c.queries) for c in chunks)
    bar = None
    if progress:
        from tqdm import tqdm  # lazy: only for the progress bar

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
