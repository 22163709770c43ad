#!/usr/bin/env python3
"""Memory per cell on a large map, numba compile time, and warm start-up time.

    python benchmarks/bench_memory.py [--size 4096] [--density 0.2] [--seed 2024]
                                      [--algorithms jps,bjps,ibjps] [--out benchmarks/results]

1. Memory: a ``size`` x ``size`` map with ``density`` random obstacles (seeded) is planned corner to corner
   (and across the other diagonal) with each algorithm, each in a fresh subprocess so that one algorithm's
   peak does not hide another's. Reported per map cell: ``Planner.search_state_bytes()`` (the per-cell state,
   the node pools, the padded grid), the peak of numpy/Python allocations traced by ``tracemalloc`` while
   the Planner is built and queried, and the increase of the process's peak RSS over the same span (Linux:
   VmHWM reset through /proc/self/clear_refs; elsewhere ru_maxrss). Target: at most 16 bytes of search
   state per cell.
2. Compile: a fresh process with ``NUMBA_CACHE_DIR`` pointing to an empty temporary folder imports ibjps and
   plans with each algorithm (first call = compile); then fresh processes with that now warm cache run the
   plain ``import ibjps; ibjps.plan(...)`` snippet (target: under 1 s, interpreter start included).

Writes ``memory.md`` (also printed) and ``memory.json`` to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "movingai"
STATE_TARGET = 16.0  # bytes of search state per cell
WARM_TARGET_S = 1.0


# =========================================================================== worker (fresh process per algorithm)
def _status_kb(field: str) -> int | None:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def _reset_hwm() -> bool:
    """Reset the peak-RSS mark (Linux >= 4.0) so VmHWM measures from now on."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def make_random_map(size: int, density: float, seed: int):
    """Blocked mask (bool, size x size) with ``density`` random obstacles, built in row blocks so that no
    large temporary array inflates the process's memory."""
    import numpy as np

    rng = np.random.default_rng(seed)
    blocked = np.empty((size, size), dtype=bool)
    step = max(1, (1 << 22) // size)
    for y in range(0, size, step):
        blocked[y:y + step] = rng.random((min(step, size - y), size), dtype=np.float32) < density
    return blocked


def pick_queries(grid):
    """Free cells nearest to the four corners inside the largest connected region: two long diagonal queries."""
    import numpy as np

    labels, n = grid.connected_components()
    if n == 0:
        raise SystemExit("bench_memory: the random map has no free cell")
    counts = np.bincount(labels.ravel())
    counts[0] = 0  # label 0 = blocked cells
    big = int(np.argmax(counts))
    h, w = grid.shape
    cells = []
    for cx, cy in ((0, 0), (w - 1, h - 1), (w - 1, 0), (0, h - 1)):
        r = 1
        while True:
            y0, y1 = max(0, cy - r), min(h, cy + r + 1)
            x0, x1 = max(0, cx - r), min(w, cx + r + 1)
            ys, xs = np.nonzero((labels[y0:y1, x0:x1] == big) & ~grid.blocked[y0:y1, x0:x1])
            if len(ys):
                k = int(np.argmin((ys + y0 - cy) ** 2 + (xs + x0 - cx) ** 2))
                cells.append((int(xs[k] + x0), int(ys[k] + y0)))
                break
            r *= 2
    del labels
    return [(cells[0], cells[1]), (cells[2], cells[3])]


def worker(alg: str, size: int, density: float, seed: int) -> dict:
    import gc
    import tracemalloc

    import numpy as np

    import ibjps

    # load the compiled kernels first (cache or compile), so compile memory is not counted
    tiny = ibjps.GridMap(np.zeros((8, 8), dtype=bool))
    ibjps.Planner(tiny).plan((0, 0), (7, 5), algorithm=alg)

    t0 = time.perf_counter()
    grid = ibjps.GridMap(make_random_map(size, density, seed), name=f"random{size}-{density:g}-seed{seed}")
    queries = pick_queries(grid)
    build_s = time.perf_counter() - t0
    gc.collect()

    rss0 = _status_kb("VmRSS")
    hwm_ok = _reset_hwm()
    ru0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    tracemalloc.start()
    tr0, _ = tracemalloc.get_traced_memory()

    t1 = time.perf_counter()
    planner = ibjps.Planner(grid)
    construct_s = time.perf_counter() - t1
    tr_after_construct, _ = tracemalloc.get_traced_memory()
    results = []
    for s, g in queries:
        t2 = time.perf_counter()
        res = planner.plan(s, g, algorithm=alg)
        wall = time.perf_counter() - t2
        results.append({"start": s, "goal": g, "found": res.found, "length": res.length,
                        "expanded": res.nodes_expanded, "generated": res.nodes_generated,
                        "search_s": res.search_time_s, "plan_s": wall})
        del res
    _, tr_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    hwm = _status_kb("VmHWM")
    ru1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    state = planner.search_state_bytes()
    if hwm_ok and hwm is not None and rss0 is not None:
        rss_peak_inc = (hwm - rss0) * 1024
        rss_how = "VmHWM after reset - VmRSS before"
    else:
        rss_peak_inc = (ru1 - ru0) * 1024  # ru_maxrss is in KiB on Linux; only grows past the old peak
        rss_how = "ru_maxrss increase (lower bound: earlier peaks hide part of it)"
    return {"algorithm": alg, "map": grid.name, "width": grid.width, "height": grid.height,
            "cells": grid.n_cells, "blocked_share": float(grid.blocked.mean()), "map_build_s": build_s,
            "planner_construct_s": construct_s, "state": state, "queries": results,
            "traced_construct_bytes": tr_after_construct - tr0, "traced_peak_bytes": tr_peak - tr0,
            "rss_peak_increase_bytes": rss_peak_inc, "rss_method": rss_how,
            "gridmap_blocked_bytes": int(grid.blocked.nbytes)}


# =========================================================================== compile and start-up
SNIPPET = r"""
import json, sys, time
t0 = time.perf_counter()
import ibjps
t1 = time.perf_counter()
grid = ibjps.load_map(sys.argv[1])
start, goal = (int(sys.argv[2]), int(sys.argv[3])), (int(sys.argv[4]), int(sys.argv[5]))
t2 = time.perf_counter()
out = {"import_s": t1 - t0, "load_map_s": t2 - t1, "first_calls": {}}
for alg in sys.argv[6].split(","):
    t = time.perf_counter()
    r = ibjps.plan(grid, start, goal, algorithm=alg)
    out["first_calls"][alg] = {"s": time.perf_counter() - t, "found": bool(r.found), "length": r.length}
out["total_in_process_s"] = time.perf_counter() - t0
print("RESULT " + json.dumps(out))
"""

TARGET_SNIPPET = "import ibjps, sys; g = ibjps.load_map(sys.argv[1]); " \
                 "r = ibjps.plan(g, (int(sys.argv[2]), int(sys.argv[3])), (int(sys.argv[4]), int(sys.argv[5]))); " \
                 "assert r.found"


def _run(cmd, env, timeout):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    result = None
    for line in p.stdout.splitlines():
        if line.startswith("RESULT "):
            result = json.loads(line[7:])
    return {"rc": p.returncode, "wall_s": wall, "result": result, "stderr_tail": p.stderr.strip()[-600:]}


def compile_and_startup(map_path: Path, start, goal, algorithms, timeout, warm_runs: int) -> dict:
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="ibjps-numba-cache-") as cache:
        env["NUMBA_CACHE_DIR"] = cache
        args = [str(map_path), *map(str, start), *map(str, goal), ",".join(algorithms)]
        cold = _run([sys.executable, "-c", SNIPPET, *args], env, timeout)
        n_files = sum(1 for _ in Path(cache).rglob("*") if _.is_file())
        warm_break = _run([sys.executable, "-c", SNIPPET, *args], env, timeout)
        targets = [_run([sys.executable, "-c", TARGET_SNIPPET, *args[:5]], env, timeout) for _ in range(warm_runs)]
        cli = None
        try:
            from ibjps.cli import COMMANDS

            if "plan" in COMMANDS:
                cmd = [sys.executable, "-m", "ibjps", "plan", str(map_path), "--start", f"{start[0]},{start[1]}",
                       "--goal", f"{goal[0]},{goal[1]}"]
                cli = {"cmd": cmd[1:], "runs": [_run(cmd, env, timeout) for _ in range(warm_runs)]}
        except Exception as exc:  # noqa: BLE001 - the CLI is optional here
            cli = {"error": f"{type(exc).__name__}: {exc}"}
        # and python's own start-up for reference
        bare = [_run([sys.executable, "-c", "pass"], env, timeout) for _ in range(3)]
        imp = [_run([sys.executable, "-c", "import ibjps"], env, timeout) for _ in range(3)]
    return {"map": str(map_path), "start": start, "goal": goal, "cold": cold, "cache_files": n_files,
            "warm_breakdown": warm_break, "warm_target_runs": targets, "cli_plan": cli,
            "python_bare_s": min(b["wall_s"] for b in bare), "python_import_ibjps_s": min(i["wall_s"] for i in imp)}


# =========================================================================== report
def report(meta, mem, comp, args) -> str:
    from _bench_common import NOISE_NOTE, fmt_num, machine_lines, md_table

    L = ["# ibjps memory, compile and start-up benchmark", ""]
    L += machine_lines(meta)
    L += ["", f"> {NOISE_NOTE}", ""]
    if mem:
        m0 = next(iter(m for m in mem if "state" in m), None)
        if m0:
            L += [f"## Memory on a {m0['width']}x{m0['height']} map ({m0['cells']:,} cells, "
                  f"{100 * m0['blocked_share']:.1f} % random obstacles, seed {args.seed})", "",
                  "State columns come from `Planner.search_state_bytes()`: per-cell search state, padded passability "
                  "grid, node pools (grow with the nodes a query touches). `traced peak` = peak "
                  "of Python/numpy allocations (tracemalloc) while building the Planner and running both queries; "
                  "`RSS peak +` = increase of the process's peak resident memory over the same span (includes "
                  "allocations numba makes inside kernels, which tracemalloc does not see). The map itself "
                  f"(`GridMap.blocked`, {m0['gridmap_blocked_bytes'] / m0['cells']:.0f} byte/cell) existed before "
                  "and is not counted.", ""]
        rows = []
        for m in mem:
            if "state" not in m:
                rows.append([m["algorithm"]] + ["-"] * 9 + [m.get("error", "failed")])
                continue
            c = m["cells"]
            st = m["state"]
            mapwise = st["per_cell_state"] + st["grid"]
            total = mapwise + st["node_pools"]
            q = m["queries"]
            rows.append([m["algorithm"], f"{st['per_cell_state'] / c:.2f}", f"{st['grid'] / c:.2f}",
                         f"**{mapwise / c:.2f}**" + ("" if mapwise / c <= STATE_TARGET else " (over)"),
                         f"{st['node_pools'] / c:.2f}",
                         f"{total / c:.2f}" + ("" if total / c <= STATE_TARGET else " (over)"),
                         f"{m['traced_peak_bytes'] / c:.2f}", f"{m['rss_peak_increase_bytes'] / c:.2f}",
                         ", ".join(fmt_num(x["expanded"]) for x in q),
                         ", ".join(f"{x['search_s']:.2f} / {x['plan_s']:.2f}" for x in q),
                         "yes" if all(x["found"] for x in q) else "NOT FOUND"])
        L += md_table(["algorithm", "per-cell state", "padded grid", "map-proportional (target)",
                       "node pools (this query)", "total incl. pools", "traced peak", "RSS peak +",
                       "expanded (2 queries)", "search s / plan s (2 queries)", "found"], rows)
        L += ["", f"All memory columns in bytes per map cell. Target: at most {STATE_TARGET:g} bytes of search state "
              "per cell; `map-proportional` is the state that exists for every cell whatever the query (per-cell "
              "references + the padded grid); the node pools grow with the nodes one query touches (on a random map "
              "JPS finds jump points almost everywhere, so jps/bjps touch very many nodes), so `total incl. "
              "pools` is query-dependent. `plan s` > `search s` when the pools had to grow: the search is then "
              f"re-run with larger pools. RSS method: {mem[0].get('rss_method', '-')}.", ""]
    if comp:
        cold, wb = comp["cold"], comp["warm_breakdown"]
        L += ["## Compile time and start-up", "",
              f"Map {Path(comp['map']).name}, query {tuple(comp['start'])} -> {tuple(comp['goal'])}. Each line is a "
              "fresh `python` process; `cold` has `NUMBA_CACHE_DIR` set to an empty temporary folder, the others "
              "reuse what the cold run cached.", ""]
        rows = []
        for label, r in (("cold (empty cache)", cold), ("warm cache", wb)):
            res = r.get("result") or {}
            fc = res.get("first_calls", {})
            rows.append([label, f"{r['wall_s']:.2f}", f"{res['import_s']:.2f}" if "import_s" in res else "-"] +
                        [f"{fc[a]['s']:.3f}" if a in fc else "-" for a in comp_algs(comp)] +
                        ["ok" if r["rc"] == 0 else f"exit {r['rc']}"])
        L += md_table(["process", "process wall s", "import s"] + [f"first {a} s" for a in comp_algs(comp)] +
                      ["status"], rows)
        if cold["rc"] != 0 or wb["rc"] != 0:
            L += ["", "**The start-up part failed** (the package did not import or plan in a fresh process; at "
                  "the time "
                  "of this run the search kernel was being edited), so no compile or warm-start figure is reported. "
                  f"stderr: `{(cold['stderr_tail'] or wb['stderr_tail'])[-300:]}`", ""]
            L += [f"Wall time of the whole run: {meta['elapsed_s']:.0f} s", ""]
            return "\n".join(L)
        tw = [t["wall_s"] for t in comp["warm_target_runs"] if t["rc"] == 0]
        best = min(tw) if tw else math.nan
        med = sorted(tw)[len(tw) // 2] if tw else math.nan
        L += ["", f"Warm start, `python -c \"{TARGET_SNIPPET}\"` (default algorithm), whole process: "
              f"min {best:.2f} s, median {med:.2f} s over {len(comp['warm_target_runs'])} runs — target under "
              f"{WARM_TARGET_S:g} s: **{'yes' if best < WARM_TARGET_S else 'no'}** (median "
              f"{'yes' if med < WARM_TARGET_S else 'no'}). For scale: `python -c pass` {comp['python_bare_s']:.2f} s, "
              f"`python -c \"import ibjps\"` {comp['python_import_ibjps_s']:.2f} s.",
              f"Numba compile: {first_compile(comp)}; the cold run wrote {comp['cache_files']} cache files.", ""]
        cli = comp.get("cli_plan")
        if cli is None:
            L += ["`ibjps plan` does not exist in this checkout, so the snippet above stands in for the CLI.", ""]
        elif "error" in cli:
            L += [f"`ibjps plan` check failed: {cli['error']}", ""]
        else:
            ok = [r["wall_s"] for r in cli["runs"] if r["rc"] == 0]
            bad = [r for r in cli["runs"] if r["rc"] != 0]
            if ok:
                cb, cm = min(ok), sorted(ok)[len(ok) // 2]
                L += [f"Warm start through the CLI, `python -m ibjps plan {Path(comp['map']).name} --start "
                      f"{comp['start'][0]},{comp['start'][1]} --goal {comp['goal'][0]},{comp['goal'][1]}`: "
                      f"min {cb:.2f} s, median {cm:.2f} s over {len(ok)} runs — under {WARM_TARGET_S:g} s: "
                      f"**{'yes' if cb < WARM_TARGET_S else 'no'}**.", ""]
            if bad:
                L += [f"`ibjps plan` failed {len(bad)} time(s): exit {bad[0]['rc']}: "
                      f"{bad[0]['stderr_tail'][-200:]}", ""]
    L += [f"Wall time of the whole run: {meta['elapsed_s']:.0f} s", ""]
    return "\n".join(L)


def comp_algs(comp):
    res = (comp["cold"].get("result") or comp["warm_breakdown"].get("result") or {})
    return list(res.get("first_calls", {}))


def first_compile(comp) -> str:
    c = (comp["cold"].get("result") or {}).get("first_calls", {})
    w = (comp["warm_breakdown"].get("result") or {}).get("first_calls", {})
    if not c or not w:
        return "n/a (a run failed)"
    first = next(iter(c))
    later = [a for a in c if a != first]
    extra = max((c[a]["s"] - w.get(a, {}).get("s", 0.0) for a in later), default=0.0)
    return (f"the first `plan` ({first}) took {c[first]['s']:.1f} s cold vs {w[first]['s']:.2f} s warm, so compiling "
            f"costs about {c[first]['s'] - w[first]['s']:.0f} s; the later algorithms "
            f"({', '.join(later) or '-'}) needed at most {max(extra, 0.0):.2f} s more than warm")


# =========================================================================== main
def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--size", type=int, default=4096, help="map side in cells (default 4096)")
    p.add_argument("--density", type=float, default=0.2, help="share of random obstacles (default 0.2)")
    p.add_argument("--seed", type=int, default=2024)
    p.add_argument("--algorithms", default="jps,bjps,ibjps")
    p.add_argument("--compile-algorithms", default="ibjps,jps,bjps,astar",
                   help="algorithms planned in the cold/warm start-up processes, first one = the default planner")
    p.add_argument("--data", type=Path, default=DEFAULT_DATA)
    p.add_argument("--out", type=Path, default=HERE / "results")
    p.add_argument("--timeout", type=float, default=900.0, help="per subprocess (s)")
    p.add_argument("--warm-runs", type=int, default=5)
    p.add_argument("--skip-memory", action="store_true")
    p.add_argument("--skip-compile", action="store_true")
    p.add_argument("--worker", help=argparse.SUPPRESS)
    args = p.parse_args(argv)

    if args.worker:
        print("RESULT " + json.dumps(worker(args.worker, args.size, args.density, args.seed)))
        return 0

    from _bench_common import machine_info

    t0 = time.perf_counter()
    meta = machine_info()
    mem = []
    if not args.skip_memory:
        for alg in [a for a in args.algorithms.split(",") if a]:
            print(f"bench_memory: {alg} on {args.size}x{args.size} ...", file=sys.stderr)
            cmd = [sys.executable, __file__, "--worker", alg, "--size", str(args.size), "--density",
                   str(args.density), "--seed", str(args.seed)]
            try:
                r = _run(cmd, dict(os.environ), args.timeout)
                if r["result"] is None:
                    mem.append({"algorithm": alg, "error": f"rc {r['rc']}: {r['stderr_tail'][-300:]}"})
                else:
                    mem.append(r["result"] | {"worker_wall_s": r["wall_s"]})
            except subprocess.TimeoutExpired:
                mem.append({"algorithm": alg, "error": f"timed out after {args.timeout:g} s"})
    comp = None
    if not args.skip_compile:
        print("bench_memory: compile and start-up ...", file=sys.stderr)
        import ibjps

        mp = args.data / "dao" / "den011d.map"
        scen = ibjps.load_scenarios(mp.with_suffix(".map.scen"))
        hardest = scen[len(scen) - 1]
        comp = compile_and_startup(mp, hardest.start, hardest.goal,
                                   [a for a in args.compile_algorithms.split(",") if a], args.timeout, args.warm_runs)
    meta["elapsed_s"] = time.perf_counter() - t0
    meta["loadavg_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    md = report(meta, mem, comp, args)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "memory.md").write_text(md + "\n")
    (args.out / "memory.json").write_text(json.dumps({"meta": meta, "memory": mem, "compile": comp}, indent=1,
                                                     default=str) + "\n")
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
