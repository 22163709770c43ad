#!/usr/bin/env python3
"""Scaling of ``ibjps bench``: the same job on 1 and 2 local worker processes and on a 2-worker Dask
``LocalCluster`` (scheduler and worker processes on loopback), queries per second and the Dask overhead.

    python3 benchmarks/bench_scale.py [--data ../shared/data/movingai] [--algorithms jps,bjps,ibjps]
                                      [--limit N] [--runs 1-proc,2-proc,dask] [--out benchmarks/results]

Each run is the whole job as ``ibjps bench`` runs it (``ibjps.experiments.bench.run``): spawning and warming
the workers, every query planned and checked, rows collected. The cluster's own start-up is timed apart and is
not part of its run. The rows of every run are compared (timings aside): they must be identical.
Writes ``scale.md`` (printed too) and ``scale.json`` to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _bench_common import NOISE_NOTE, machine_info, machine_lines, md_table  # noqa: E402
from ibjps.experiments import bench  # noqa: E402

HERE = Path(__file__).resolve().parent
DEFAULT_DATA = HERE.parents[1] / "shared" / "data" / "movingai"
RUNS = ("1-proc", "2-proc", "dask")


def run_one(kind: str, base: bench.BenchSpec) -> dict:
    fields = dict(base.__dict__)
    start_s = 0.0
    if kind == "dask":
        from distributed import LocalCluster

        t0 = time.perf_counter()
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None)
        start_s = time.perf_counter() - t0
        try:
            t0 = time.perf_counter()
            result = bench.run(bench.BenchSpec(**{**fields, "scheduler": cluster.scheduler_address}))
            total = time.perf_counter() - t0
        finally:
            cluster.close()
    else:
        t0 = time.perf_counter()
        result = bench.run(bench.BenchSpec(**{**fields, "workers": int(kind.split("-")[0])}))
        total = time.perf_counter() - t0
    la = os.getloadavg()
    m = result.meta
    return {"run": kind, "executor": m["executor"], "queries": m["queries"], "planner_runs": m["runs"],
            "chunks": m["chunks"], "run_s": total, "queries_per_s": m["queries"] / total,
            "cluster_start_s": start_s, "problems": len(result.problems), "loadavg_after": list(la),
            "search_s_sum": sum(r.time_s for r in result.rows), "rows": [r.without_timings() for r in result.rows]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--algorithms", default="jps,bjps,ibjps")
    ap.add_argument("--limit", type=int, default=None, help="scenarios per map (default: all)")
    ap.add_argument("--runs", default=",".join(RUNS), help=f"which runs, in order (default: {','.join(RUNS)})")
    ap.add_argument("--out", type=Path, default=HERE / "results")
    args = ap.parse_args(argv)
    runs = [r for r in args.runs.split(",") if r]
    for r in runs:
        if r not in RUNS:
            raise SystemExit(f"bench_scale: unknown run {r!r}; choose from {', '.join(RUNS)}")
    base = bench.BenchSpec(inputs=(str(args.data),), algorithms=bench.check_algorithms(args.algorithms.split(",")),
                           limit=args.limit)
    meta = machine_info()
    results = []
    for r in runs:
        print(f"bench_scale: {r} ...", file=sys.stderr, flush=True)
        results.append(run_one(r, base))
        x = results[-1]
        print(f"  {x['queries']} queries in {x['run_s']:.1f} s = {x['queries_per_s']:.0f} queries/s "
              f"(load after {x['loadavg_after'][0]:.2f})", file=sys.stderr, flush=True)
    meta["loadavg_end"] = list(os.getloadavg())
    identical = all(x["rows"] == results[0]["rows"] for x in results[1:])
    by = {x["run"]: x for x in results}

    lines = ["# ibjps bench scaling", ""] + machine_lines(meta)
    lines += [f"- job: every scenario of {args.data} ({'all' if args.limit is None else args.limit} per map), "
              f"planners {args.algorithms}, every path checked", "", f"> {NOISE_NOTE}", ""]
    rows = []
    for x in results:
        speed = x["queries_per_s"] / by["1-proc"]["queries_per_s"] if "1-proc" in by else float("nan")
        rows.append([x["run"], x["executor"], x["queries"], x["chunks"], f"{x['run_s']:.1f}",
                     f"{x['queries_per_s']:.0f}", f"{speed:.2f}",
                     f"{x['cluster_start_s']:.1f}" if x["run"] == "dask" else "-",
                     f"{x['search_s_sum']:.1f}", f"{x['loadavg_after'][0]:.2f}", x["problems"]])
    lines += md_table(["run", "executor", "queries", "chunks", "run s", "queries/s", "vs 1 process",
                       "cluster start s (not in run)", "sum of search times s", "load (1 min) after", "problems"],
                      rows, "llrrrrrrrrr")
    if "dask" in by and "2-proc" in by:
        d, p = by["dask"], by["2-proc"]
        lines += ["", f"Dask overhead against 2 local processes on the same job: {d['run_s'] - p['run_s']:+.1f} s "
                      f"({100 * (d['run_s'] / p['run_s'] - 1):+.1f} %), plus {d['cluster_start_s']:.1f} s to start "
                      "the LocalCluster."]
    lines += ["", f"Rows identical across the runs (timings aside): {'yes' if identical else '**no**'}.", ""]
    md = "\n".join(lines)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "scale.md").write_text(md)
    doc = {"meta": meta, "runs": [{k: v for k, v in x.items() if k != "rows"} for x in results],
           "rows_identical": identical}
    (args.out / "scale.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(md)
    return 0 if identical and not any(x["problems"] for x in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
