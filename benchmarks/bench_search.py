#!/usr/bin/env python3
"""Search-core benchmark over the shared MovingAI scenarios: ibjps planners side by side with warthog's C++
JPS (anchor table) and the Python peers, in one process, on the same queries.

    python benchmarks/bench_search.py [--maps arena den011d ...] [--per-map 200] [--peers tcod,pyastar2d,...]
                                      [--algorithms astar,jps,bjps,ibjps] [--out benchmarks/results]

What it measures (see benchmarks/README.md for the targets):

* ours: ``ibjps.Planner.plan`` through the public API only. ``search_time_s`` (the compiled search alone) is
  compared with warthog's search-only times; the wall time of the whole ``plan`` call ("end to end") is
  compared with the Python peers, whose times are end to end as well.
* every returned path is walked cell by cell with an independent check (``_bench_common.check_path``); the
  optimal planners' lengths are compared with the scenario's optimal length.
* queries are a sample spread evenly over each ``.scen`` file (which is sorted by difficulty bucket), run in
  an order whose every prefix is also spread evenly, so a planner cut off by its time budget still covers
  all buckets; cross-planner ratios use only the queries both planners ran.

Writes ``search.md`` (also printed), ``search.json`` (summaries) and ``search_rows.csv`` (one row per query and
planner) to ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import gc
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ibjps  # noqa: E402
from _bench_common import (  # noqa: E402
    NOISE_NOTE,
    check_path,
    fmt_num,
    fmt_ratio,
    fmt_us,
    length_tolerance,
    machine_info,
    machine_lines,
    md_table,
    mean,
    pct,
    polyline_length,
)
from ibjps.experiments.peers import PEER_MODULES, PEER_NAMES, make_peers  # noqa: E402

HERE = Path(__file__).resolve().parent
DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "movingai"
WARTHOG_CSV = HERE / "data" / "warthog_jps.csv"
DEFAULT_ALGORITHMS = ("astar", "jps", "bjps", "ibjps")
#: presets that must return the optimal 8-connected length (checked against the scenario file)
OPTIMAL = {"dijkstra", "astar", "a*", "jps", "bjps", "JPS", "BJPS"}
PEERS = PEER_NAMES
WARTHOG_TARGET = 3.0  # ours / warthog, jps mean search time, every 512x512 map
TCOD_TARGET = 10.0  # tcod / ours, end to end, on the 512x512 maps except TCOD_EXEMPT
#: 512x512 maps where warthog's own C++ JPS is only ~6-11x tcod, so the tcod target cannot apply (issue 32):
#: there our jps is held to WARTHOG_CLOSE_TARGET of warthog instead (search only)
TCOD_EXEMPT = ("maze512-1-0", "random512-10-0", "random512-40-0")
WARTHOG_CLOSE_TARGET = 2.0


# =========================================================================== runners
@dataclass
class Runner:
    """One planner on one map: runs queries, keeps its rows, stops at its budget."""

    name: str
    kind: str  # "ours" or "peer"
    budget_s: float
    max_queries: int | None = None
    optimal: bool = True  # length must equal the scenario's optimal length
    corner_cutting_model: bool = False  # what the planner itself assumes (for the notes only)
    build_s: float = 0.0
    note: str = ""
    rows: list = field(default_factory=list)
    spent_s: float = 0.0
    done: bool = False
    stop_reason: str = ""

    def query(self, sc):  # -> dict with found, cells, wall_s, and optional search_s, expanded, ...
        raise NotImplementedError


class OursRunner(Runner):
    def __init__(self, planner: ibjps.Planner, algorithm: str, budget_s: float, repeat: int):
        super().__init__(name=algorithm, kind="ours", budget_s=budget_s, optimal=algorithm in OPTIMAL)
        self.planner = planner
        self.algorithm = algorithm
        self.repeat = max(1, repeat)

    def query(self, sc):
        plan = self.planner.plan
        best_wall = best_search = math.inf
        res = None
        for _ in range(self.repeat):
            t0 = time.perf_counter()
            res = plan(sc.start, sc.goal, algorithm=self.algorithm)
            wall = time.perf_counter() - t0
            best_wall = min(best_wall, wall)
            best_search = min(best_search, res.search_time_s)
        return {
            "found": res.found, "cells": res.cells() if res.found else None, "wall_s": best_wall,
            "search_s": best_search, "expanded": res.nodes_expanded, "generated": res.nodes_generated,
            "jump_points": res.jump_points, "length": res.length if res.found else math.inf,
            "waypoints": res.waypoints, "api_optimal": res.guaranteed_optimal,
        }


class PeerRunner(Runner):
    """A peer library through its adapter in :mod:`ibjps.experiments.peers` (the configuration ``ibjps bench
    --peers`` uses too): tcod with a no-corner-cutting CustomGraph, pyastar2d (corner cutting, diagonal cost 1),
    pathfinding's AStarFinder / BiAStarFinder, pmp's JPS."""

    def __init__(self, adapter, budget_s: float, max_queries: int | None = None):
        super().__init__(name=adapter.name, kind="peer", budget_s=budget_s, max_queries=max_queries,
                         optimal=adapter.optimal, corner_cutting_model=adapter.corner_cutting,
                         build_s=adapter.build_s, note=adapter.note)
        self.adapter = adapter

    def query(self, sc):
        a = self.adapter.query(sc.start, sc.goal)
        q = {"found": a.found, "cells": a.cells, "wall_s": a.wall_s}
        if a.reset_s is not None:
            q["reset_s"] = a.reset_s
        return q


# =========================================================================== sampling and data
def sample_indices(n: int, k: int) -> list[int]:
    """k indices spread evenly over 0..n-1 (first and last included); all when k <= 0 or k >= n."""
    if k <= 0 or k >= n:
        return list(range(n))
    return sorted(set(np.linspace(0, n - 1, k).round().astype(int).tolist()))


def spread_order(m: int) -> list[int]:
    """A permutation of 0..m-1 (bit-reversal order) whose every prefix is spread over the whole range."""
    if m <= 1:
        return list(range(m))
    bits = (m - 1).bit_length()
    order = []
    for i in range(1 << bits):
        r = int(f"{i:0{bits}b}"[::-1], 2)
        if r < m:
            order.append(r)
    return order


def find_maps(data: Path, wanted: list[str] | None) -> list[tuple[str, Path, Path]]:
    """(name, map path, scen path) for every ``*/*.map.scen`` under ``data``, filtered by map stem or family."""
    out = []
    for scen in sorted(data.glob("*/*.scen")):
        mp = scen.with_suffix("")
        name = mp.stem
        family = scen.parent.name
        if wanted and not ({name, mp.name, family} & set(wanted)):
            continue
        out.append((name, mp, scen))
    if wanted:
        known = {n for n, _, _ in out} | {s.parent.name for _, _, s in out} | {m.name for _, m, _ in out}
        missing = [w for w in wanted if w not in known]
        if missing:
            raise SystemExit(f"bench_search: no scenario file for {', '.join(missing)} under {data}")
    return out


def load_warthog(path: Path = WARTHOG_CSV) -> dict:
    """{(map, alg): {mean_us, median_us, p99_us, mean_expanded, queries}} from the anchor table."""
    out = {}
    with open(path, newline="") as f:
        rows = [line for line in f if not line.startswith("#")]
    for r in csv.DictReader(rows):
        out[(r["map"], r["alg"])] = {k: float(v) for k, v in r.items() if k not in ("map", "alg")}
    return out


# =========================================================================== overhead
def measure_overhead(algorithms, n: int = 2000) -> dict:
    """Fixed per-call cost: ``plan`` between two adjacent cells of an open 3x3 map (median wall time and median
    ``search_time_s``, the latter being numba dispatch + query set-up + a one-expansion search), and the cost
    of a bare ``perf_counter`` pair."""
    grid = ibjps.GridMap(np.zeros((3, 3), dtype=bool), name="open3x3")
    planner = ibjps.Planner(grid)
    out = {"query": "open 3x3 map, (0, 1) -> (1, 1)", "n": n, "algorithms": {}}
    pc = time.perf_counter
    timer = []
    for _ in range(n):
        t0 = pc()
        timer.append(pc() - t0)
    out["timer_s"] = float(np.median(timer))
    for alg in algorithms:
        for _ in range(20):
            planner.plan((0, 1), (1, 1), algorithm=alg)
        walls, searches = [], []
        for _ in range(n):
            t0 = pc()
            r = planner.plan((0, 1), (1, 1), algorithm=alg)
            walls.append(pc() - t0)
            searches.append(r.search_time_s)
        out["algorithms"][alg] = {"plan_wall_s": float(np.median(walls)), "search_s": float(np.median(searches)),
                                  "plan_wall_p95_s": pct(walls, 95), "search_p95_s": pct(searches, 95)}
    return out


# =========================================================================== one map
def run_map(name, map_path, scen_path, args, algorithms, peers, notes) -> dict:
    grid = ibjps.load_map(map_path)
    scen = ibjps.load_scenarios(scen_path)
    blocked = np.asarray(grid.blocked)
    two_dec = str(scen.version) == "1.0"
    idx = sample_indices(len(scen), args.per_map)
    sample = [scen[i] for i in idx]
    order = spread_order(len(sample))

    planner = ibjps.Planner(grid)
    runners: list[Runner] = [OursRunner(planner, alg, args.budget_s, args.repeat) for alg in algorithms]
    if "tcod" in peers:
        runners += [PeerRunner(a, args.budget_s) for a in make_peers("tcod", blocked)]
    if "pyastar2d" in peers:
        runners += [PeerRunner(a, args.budget_s) for a in make_peers("pyastar2d", blocked)]
    if "pathfinding" in peers:
        runners += [PeerRunner(a, args.slow_budget_s, args.pathfinding_max) for a in make_peers("pathfinding", blocked)]
    if "pmp" in peers:
        try:
            runners += [PeerRunner(a, args.pmp_budget_s, args.pmp_max) for a in make_peers("pmp", blocked)]
        except Exception as exc:  # noqa: BLE001 - an incompatible peer must not stop the benchmark
            notes.append(f"pmp on {name}: adapter failed ({type(exc).__name__}: {exc}); skipped")

    # warm-up (untimed): loads the numba cache / compiles, grows the node pools, touches the peers' buffers
    first = sample[0]
    for r in runners:
        if r.kind == "ours" or r.name in ("tcod", "pyastar2d"):
            r.query(first)

    gc.collect()
    gc.freeze()  # objects alive now (peer graphs, map) are not rescanned by the collector during timing
    t_map = time.perf_counter()
    for pos in order:
        sc = sample[pos]
        for r in runners:
            if r.done:
                continue
            t0 = time.perf_counter()
            try:
                q = r.query(sc)
            except Exception as exc:  # noqa: BLE001 - report and stop this planner on this map
                r.done, r.stop_reason = True, f"error: {type(exc).__name__}: {exc}"
                notes.append(f"{r.name} on {name}: {r.stop_reason}")
                continue
            r.rows.append(_judge(name, r, sc, idx[pos], q, blocked, two_dec))
            r.spent_s += time.perf_counter() - t0
            if len(r.rows) >= len(sample):
                r.done = True
            elif r.spent_s > r.budget_s:
                r.done, r.stop_reason = True, f"time budget {r.budget_s:g} s"
            elif r.max_queries is not None and len(r.rows) >= r.max_queries:
                r.done, r.stop_reason = True, f"query cap {r.max_queries}"
    gc.unfreeze()
    elapsed = time.perf_counter() - t_map
    return {"map": name, "family": scen_path.parent.name, "width": grid.width, "height": grid.height,
            "blocked_share": float(blocked.mean()), "scenarios_in_file": len(scen), "sampled": len(sample),
            "two_decimal_lengths": two_dec, "elapsed_s": elapsed, "runners": runners}


def _judge(map_name, runner: Runner, sc, scen_index, q, blocked, two_dec) -> dict:
    """One CSV row: the query, what came back, and the independent checks."""
    opt = float(sc.optimal_length)
    row = {"map": map_name, "planner": runner.name, "kind": runner.kind, "scen_index": scen_index,
           "scen_line": sc.line, "bucket": sc.bucket, "sx": sc.start[0], "sy": sc.start[1], "gx": sc.goal[0],
           "gy": sc.goal[1], "optimal": opt, "found": bool(q["found"]), "wall_s": q["wall_s"],
           "search_s": q.get("search_s"), "expanded": q.get("expanded"), "generated": q.get("generated"),
           "reset_s": q.get("reset_s")}
    if q["found"]:
        valid, reason, step_len = check_path(blocked, q["cells"], sc.start, sc.goal)
    else:
        valid, reason, step_len = False, "no path returned", math.inf
    # the length a planner reports (ours) or the one its path has under our model (peers)
    length = q.get("length", step_len)
    row.update(valid=valid, reason=reason, step_length=step_len, length=length,
               ratio=(length / opt) if opt > 0 and math.isfinite(length) else math.nan)
    tol = length_tolerance(opt, two_dec)
    row["mismatch"] = bool(runner.optimal and (not q["found"] or abs(length - opt) > tol))
    if runner.kind == "ours" and q["found"]:
        # the reported length must be the Euclidean length along the waypoints; for unpruned planners also the
        # step-by-step length of the dense path
        consistent = abs(polyline_length(q["waypoints"]) - length) <= 1e-6 * max(1.0, length)
        if runner.optimal:
            consistent &= abs(step_len - length) <= 1e-6 * max(1.0, length)
        row["length_consistent"] = bool(consistent)
        row["api_optimal"] = q["api_optimal"]
    return row


# =========================================================================== summaries
def summarise(res: dict) -> dict:
    per = {}
    for r in res["runners"]:
        rows = r.rows
        n = len(rows)
        found = [x for x in rows if x["found"]]
        s = {"planner": r.name, "kind": r.kind, "n": n, "sampled": res["sampled"], "build_s": r.build_s,
             "stopped": r.stop_reason if n < res["sampled"] else "", "optimal": r.optimal, "note": r.note,
             "found": len(found), "valid": sum(x["valid"] for x in rows),
             "mismatches": sum(x["mismatch"] for x in rows) if r.optimal else None,
             "wall_mean_s": mean([x["wall_s"] for x in rows]), "wall_median_s": pct([x["wall_s"] for x in rows], 50)}
        ratios = [x["ratio"] for x in found if math.isfinite(x["ratio"])]
        s["ratio_median"] = pct(ratios, 50)
        s["ratio_min"] = float(min(ratios)) if ratios else math.nan
        s["ratio_max"] = float(max(ratios)) if ratios else math.nan
        if r.kind == "ours":
            st = [x["search_s"] for x in rows]
            s.update(search_median_s=pct(st, 50), search_mean_s=mean(st), search_p95_s=pct(st, 95),
                     expanded_mean=mean([x["expanded"] for x in rows]),
                     generated_mean=mean([x["generated"] for x in rows]),
                     length_inconsistent=sum(not x.get("length_consistent", True) for x in found),
                     api_optimal_disagrees=sum(x.get("api_optimal") != r.optimal for x in found))
        if any(x.get("reset_s") is not None for x in rows):
            s["reset_mean_s"] = mean([x["reset_s"] for x in rows if x.get("reset_s") is not None])
        bad = [x for x in rows if not x["valid"] or x["mismatch"]]
        s["examples_bad"] = [{k: x[k] for k in ("scen_line", "sx", "sy", "gx", "gy", "optimal", "length", "reason")}
                             for x in bad[:3]]
        per[r.name] = s
    return per


def common_ratio(rows_a, rows_b, key):
    """(mean_b / mean_a, median_b / median_a, n) of ``key`` over the queries both ran."""
    a = {x["scen_index"]: x[key] for x in rows_a}
    b = {x["scen_index"]: x[key] for x in rows_b}
    common = sorted(set(a) & set(b))
    if not common:
        return math.nan, math.nan, 0
    va = np.array([a[i] for i in common], dtype=float)
    vb = np.array([b[i] for i in common], dtype=float)
    return float(vb.mean() / va.mean()), float(np.median(vb) / np.median(va)), len(common)


# =========================================================================== report
def report(meta, overhead, maps, summaries, comparisons, notes, args) -> str:
    L = ["# ibjps search benchmark", ""]
    L += machine_lines(meta)
    L += [f"- sample: {args.per_map if args.per_map > 0 else 'all'} scenarios per map, spread evenly over each "
          f".scen file (all buckets); repeats per query: {args.repeat} (min kept)",
          f"- budgets per planner and map: ours/tcod/pyastar2d {args.budget_s:g} s; pathfinding "
          f"{args.slow_budget_s:g} s and at most {args.pathfinding_max} queries per finder; pmp "
          f"{args.pmp_budget_s:g} s and at most {args.pmp_max} queries. A planner over budget stops; the queries "
          "it ran are still spread over all buckets, and every ratio below uses only the queries both sides ran.",
          "", f"> {NOISE_NOTE}", ""]

    # --- headline: jps vs warthog and vs tcod on the 512x512 maps
    L += ["## Targets", ""]
    rows = []
    fails_w = fails_t = 0
    for m in maps:
        c = comparisons[m["map"]]
        big = m["width"] == 512 and m["height"] == 512
        rw, rt = c.get("jps_vs_warthog"), c.get("tcod_vs_jps_e2e")
        if big and rw is not None and math.isfinite(rw) and rw > WARTHOG_TARGET:
            fails_w += 1
        exempt = m["map"] in TCOD_EXEMPT
        if exempt:  # the tcod target does not apply: ours within WARTHOG_CLOSE_TARGET of warthog instead
            known = big and rw is not None and math.isfinite(rw)
            met = known and rw <= WARTHOG_CLOSE_TARGET
        else:
            known = big and rt is not None and math.isfinite(rt)
            met = known and rt >= TCOD_TARGET
        if known and not met:
            fails_t += 1
        rows.append([m["map"], f"{m['width']}x{m['height']}",
                     fmt_us(c.get("jps_mean_s")), fmt_num(c.get("warthog_mean_us")), fmt_ratio(rw),
                     ("yes" if rw <= WARTHOG_TARGET else "**no**") if big and rw is not None and math.isfinite(rw)
                     else ("-" if not big else "n/a"),
                     fmt_ratio(rt),
                     (("yes" if met else "**no**") + (f" (ours / warthog ≤ {WARTHOG_CLOSE_TARGET:g}x)" if exempt
                                                      else "")) if known else ("-" if not big else "n/a")])
    L += md_table(["map", "size", "our jps mean search µs", "warthog jps mean µs", "ours / warthog",
                   f"≤ {WARTHOG_TARGET:g}x (512 maps)", "tcod / our jps (end to end)",
                   f"≥ {TCOD_TARGET:g}x (512 maps; on {', '.join(TCOD_EXEMPT)}: ours / warthog "
                   f"≤ {WARTHOG_CLOSE_TARGET:g}x instead)"],
                  rows, "llrrrlrl")
    L += ["", f"512x512 maps missing the warthog target: {fails_w}; missing the tcod target (or its replacement on "
          f"the three exempt maps): {fails_t}.",
          "Warthog's mean is over every scenario of the file; ours is over the sample (spread evenly, so comparable "
          "but not identical). tcod ratio = mean tcod query time / mean `Planner.plan` wall time (jps), common "
          "queries.", ""]

    # --- overhead
    L += ["## Fixed per-call overhead", "",
          f"Query: {overhead['query']}, median of {overhead['n']} calls. `plan` wall = the whole public call "
          "(argument checks, preset resolution, compiled search, path extraction, result object); `search_time_s` "
          "= the timed compiled call (numba dispatch + query set-up + one expansion). A bare `perf_counter` pair "
          f"costs {fmt_us(overhead['timer_s'])} µs.", ""]
    L += md_table(["algorithm", "plan wall median µs", "plan wall p95 µs", "search_time_s median µs",
                   "search_time_s p95 µs"],
                  [[a, fmt_us(v["plan_wall_s"]), fmt_us(v["plan_wall_p95_s"]), fmt_us(v["search_s"]),
                    fmt_us(v["search_p95_s"])] for a, v in overhead["algorithms"].items()])
    L += ["", "On the small maps warthog's whole jps search takes under 15 µs, so there the ratio is dominated by this "
          "fixed cost; the next table also shows the jps ratio with our trivial-call `search_time_s` subtracted "
          "(a diagnostic, not the target).", ""]

    # --- jps vs warthog detail
    L += ["## jps vs warthog (search only)", ""]
    ov = overhead["algorithms"].get("jps", {}).get("search_s", 0.0)
    rows = []
    for m in maps:
        s = summaries[m["map"]].get("jps")
        c = comparisons[m["map"]]
        if not s:
            continue
        net = (s["search_mean_s"] - ov) * 1e6
        wm = c.get("warthog_mean_us")
        rows.append([m["map"], f"{s['n']}/{m['scenarios_in_file']}", fmt_us(s["search_median_s"]),
                     fmt_us(s["search_mean_s"]), fmt_us(s["search_p95_s"]), fmt_num(c.get("warthog_median_us")),
                     fmt_num(wm), fmt_num(c.get("warthog_p99_us")), fmt_ratio(c.get("jps_vs_warthog")),
                     fmt_ratio(net / wm) if wm else "-", fmt_num(s["expanded_mean"]),
                     fmt_num(c.get("warthog_expanded"))])
    L += md_table(["map", "queries (ours/file)", "ours median µs", "ours mean µs", "ours p95 µs",
                   "warthog median µs", "warthog mean µs", "warthog p99 µs", "ratio (means)",
                   "ratio net of call overhead", "ours mean expanded", "warthog mean expanded"], rows)
    L += [""]

    # --- all of ours, per map
    L += ["## Our planners per map", "",
          "search = `search_time_s` (compiled search only); plan = wall time of `Planner.plan` (end to end). "
          "valid = the dense path `res.cells()` passes the independent check (free cells, 8-neighbour steps, no "
          "corner cutting, right endpoints). Optimal planners: mismatches = length off the scenario's optimum "
          "(1e-4 relative; ±0.005 for the 2-decimal bg512 file) or no path. `ibjps` (weighted, pruned): "
          "length / optimum (pruned any-angle paths can be shorter than the 8-connected optimum).", ""]
    rows = []
    for m in maps:
        for name, s in summaries[m["map"]].items():
            if s["kind"] != "ours":
                continue
            qual = (f"{s['mismatches']} mismatches" if s["optimal"] else
                    f"ratio med {s['ratio_median']:.4f}, min {s['ratio_min']:.4f}, max {s['ratio_max']:.4f}")
            rows.append([m["map"], name, f"{s['n']}" + (f" ({s['stopped']})" if s["stopped"] else ""),
                         fmt_us(s["search_median_s"]), fmt_us(s["search_mean_s"]), fmt_us(s["search_p95_s"]),
                         fmt_us(s["wall_mean_s"]), fmt_num(s["expanded_mean"]), f"{s['valid']}/{s['n']}", qual])
    L += md_table(["map", "planner", "queries", "search median µs", "search mean µs", "search p95 µs",
                   "plan mean µs", "mean expanded", "valid", "length"], rows, "lllrrrrrrl")
    L += [""]

    # --- bjps vs jps
    L += ["## bjps vs jps (common queries)", "",
          "Ratios bjps / jps of the means over the queries both ran (< 1 = bjps cheaper).", ""]
    rows = []
    for m in maps:
        c = comparisons[m["map"]]
        if "bjps_vs_jps_expanded" in c:
            rows.append([m["map"], c["bjps_vs_jps_n"], fmt_ratio(c["bjps_vs_jps_expanded"]),
                         fmt_ratio(c["bjps_vs_jps_search"]), fmt_ratio(c["bjps_vs_jps_wall"])])
    L += md_table(["map", "queries", "expanded", "search time", "plan wall time"], rows)
    L += [""]

    # --- peers
    peer_rows = []
    for m in maps:
        ours_jps = next((r for r in m["runners"] if r.name == "jps"), None)
        for r in m["runners"]:
            if r.kind != "peer":
                continue
            s = summaries[m["map"]][r.name]
            ratio_mean, _, n_common = common_ratio(ours_jps.rows, r.rows, "wall_s") if ours_jps else (math.nan, 0, 0)
            qual = (f"{s['mismatches']} mismatches" if s["optimal"] else "") + (
                f"; ratio med {s['ratio_median']:.3f}, max {s['ratio_max']:.3f}" if s["found"] else "")
            peer_rows.append([m["map"], r.name, f"{s['n']}" + (f" ({s['stopped']})" if s["stopped"] else ""),
                              fmt_num(s["build_s"] * 1e3), fmt_num(s["wall_median_s"] * 1e3),
                              fmt_num(s["wall_mean_s"] * 1e3),
                              fmt_num(s.get("reset_mean_s", math.nan) * 1e3) if "reset_mean_s" in s else "-",
                              f"{s['valid']}/{s['n']}", qual.strip("; "), fmt_ratio(ratio_mean)])
    if peer_rows:
        L += ["## Python peers", "",
              "End to end per query (wall time of the library call; graph/grid construction is `build`, once per "
              "map). Lengths are the peers' paths measured under our model (cardinal 1, diagonal √2); valid uses "
              "the same independent check (no corner cutting). `× our jps` = peer mean / our jps `plan` mean on the "
              "common queries.", ""]
        L += md_table(["map", "peer", "queries", "build ms", "query median ms", "query mean ms",
                       "reset ms (incl.)", "valid", "length", "× our jps"], peer_rows, "lllrrrrrlr")
        L += [""]
        L += ["Peer configurations: " + "; ".join(sorted({f"`{r.name}`: {r.note}" for m in maps for r in m["runners"]
                                                         if r.kind == "peer"})), ""]

    # --- notes, caps, problems
    L += ["## Notes", ""]
    caps = [f"{m['map']}/{s['planner']}: {s['n']}/{s['sampled']} ({s['stopped']})"
            for m in maps for s in summaries[m["map"]].values() if s["stopped"]]
    L += [f"- capped: {', '.join(caps) if caps else 'nothing'}"]
    problems = []
    for m in maps:
        for s in summaries[m["map"]].values():
            if s["kind"] == "ours" and (s["valid"] < s["n"] or (s["mismatches"] or 0)
                                        or s.get("length_inconsistent") or s.get("api_optimal_disagrees")):
                problems.append(f"{m['map']}/{s['planner']}: valid {s['valid']}/{s['n']}, "
                                f"mismatches {s['mismatches']}, length inconsistent {s.get('length_inconsistent')}, "
                                f"guaranteed_optimal disagrees {s.get('api_optimal_disagrees')}; "
                                f"e.g. {s['examples_bad'][:2]}")
    L += [f"- problems in our planners: {'none' if not problems else ''}"] + [f"  - {p}" for p in problems]
    L += [f"- {n}" for n in notes]
    L += [f"- wall time of the whole run: {meta['elapsed_s']:.0f} s", ""]
    return "\n".join(L)


def _jsonable(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.integer | np.floating | np.bool_):
        return _jsonable(x.item())
    return x


# =========================================================================== main
def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--maps", nargs="*", default=None,
                   help="map names (e.g. arena den011d) or families (dao maze); comma lists work; default all")
    p.add_argument("--per-map", type=int, default=200, help="scenarios per map, spread over the file; 0 = all")
    p.add_argument("--algorithms", default=",".join(DEFAULT_ALGORITHMS),
                   help=f"our presets, comma separated (jps is always added); default {','.join(DEFAULT_ALGORITHMS)}")
    p.add_argument("--peers", default=",".join(PEERS),
                   help="Python peers to run if installed (tcod,pyastar2d,pathfinding,pmp); 'none' for none")
    p.add_argument("--data", type=Path, default=DEFAULT_DATA, help="folder with <family>/<map>.map(.scen)")
    p.add_argument("--out", type=Path, default=HERE / "results", help="where search.md/.json/_rows.csv go")
    p.add_argument("--budget-s", type=float, default=3.0,
                   help="time budget per planner per map for ours, tcod and pyastar2d (s)")
    p.add_argument("--slow-budget-s", type=float, default=3.0, help="time budget per pathfinding finder per map (s)")
    p.add_argument("--pathfinding-max", type=int, default=20, help="at most this many queries per pathfinding finder")
    p.add_argument("--pmp-budget-s", type=float, default=30.0, help="time budget for pmp per map (s)")
    p.add_argument("--pmp-max", type=int, default=3, help="at most this many pmp queries per map")
    p.add_argument("--repeat", type=int, default=1, help="run each of our queries this many times, keep the minimum")
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    t_start = time.perf_counter()
    wanted = [w for item in (args.maps or []) for w in item.split(",") if w] or None
    algorithms = [a for a in args.algorithms.split(",") if a]
    if "jps" not in algorithms:
        algorithms.insert(0, "jps")
    for a in algorithms:
        if a not in ibjps.algorithm_names():
            raise SystemExit(f"bench_search: unknown algorithm {a!r}; choose from {', '.join(ibjps.algorithm_names())}")
    req_peers = [] if args.peers.strip().lower() in ("", "none") else [x for x in args.peers.split(",") if x]
    notes, peers = [], []
    modules = PEER_MODULES
    for peer in req_peers:
        if peer not in modules:
            raise SystemExit(f"bench_search: unknown peer {peer!r}; choose from {', '.join(PEERS)}")
        try:
            __import__(modules[peer])
            peers.append(peer)
        except Exception as exc:  # noqa: BLE001 - ImportError, or a broken install
            hint = (" (not installed on purpose: python-motion-planning pulls ~1.3 GB)" if peer == "pmp"
                    else " (pip install -e '.[bench]')")
            notes.append(f"peer {peer} skipped: {type(exc).__name__}: {exc}{hint}")
    if not args.data.is_dir():
        raise SystemExit(f"bench_search: data folder {args.data} not found (use --data)")
    map_list = find_maps(args.data, wanted)
    if not map_list:
        raise SystemExit(f"bench_search: no .map.scen files under {args.data}")

    meta = machine_info(["tcod", "pyastar2d", "pathfinding", "python-motion-planning"])
    print(f"bench_search: {len(map_list)} maps, algorithms {algorithms}, peers {peers or 'none'}", file=sys.stderr)
    overhead = measure_overhead(algorithms)
    warthog = load_warthog()

    maps, summaries, comparisons = [], {}, {}
    for name, mp, sp in map_list:
        t0 = time.perf_counter()
        m = run_map(name, mp, sp, args, algorithms, peers, notes)
        maps.append(m)
        summaries[name] = summarise(m)
        by = {r.name: r for r in m["runners"]}
        c = {}
        s_jps = summaries[name]["jps"]
        c["jps_mean_s"] = s_jps["search_mean_s"]
        w = warthog.get((name, "jps"))
        if w:
            c.update(warthog_mean_us=w["mean_us"], warthog_median_us=w["median_us"], warthog_p99_us=w["p99_us"],
                     warthog_expanded=w["mean_expanded"], warthog_queries=w["queries"],
                     jps_vs_warthog=s_jps["search_mean_s"] * 1e6 / w["mean_us"])
        if "tcod" in by:
            c["tcod_vs_jps_e2e"], c["tcod_vs_jps_e2e_median"], c["tcod_common_n"] = common_ratio(
                by["jps"].rows, by["tcod"].rows, "wall_s")
        if "bjps" in by:
            c["bjps_vs_jps_expanded"], _, c["bjps_vs_jps_n"] = common_ratio(by["jps"].rows, by["bjps"].rows, "expanded")
            c["bjps_vs_jps_search"], _, _ = common_ratio(by["jps"].rows, by["bjps"].rows, "search_s")
            c["bjps_vs_jps_wall"], _, _ = common_ratio(by["jps"].rows, by["bjps"].rows, "wall_s")
        comparisons[name] = c
        print(f"  {name}: {m['sampled']} queries sampled, {time.perf_counter() - t0:.1f} s; jps mean "
              f"{fmt_us(s_jps['search_mean_s'])} µs (warthog {fmt_num(c.get('warthog_mean_us'))}), "
              f"ratio {fmt_ratio(c.get('jps_vs_warthog'))}", file=sys.stderr)

    meta["elapsed_s"] = time.perf_counter() - t_start
    meta["loadavg_end"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    md = report(meta, overhead, maps, summaries, comparisons, notes, args)

    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "search.md").write_text(md + "\n")
    fields = ["map", "planner", "kind", "scen_index", "scen_line", "bucket", "sx", "sy", "gx", "gy", "optimal",
              "found", "valid", "reason", "length", "step_length", "ratio", "mismatch", "search_s", "wall_s",
              "expanded", "generated", "reset_s", "length_consistent", "api_optimal"]
    with open(args.out / "search_rows.csv", "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        wr.writeheader()
        for m in maps:
            for r in m["runners"]:
                wr.writerows(r.rows)
    summary = {"meta": meta, "args": {k: str(v) for k, v in vars(args).items()}, "overhead": overhead,
               "maps": [{k: v for k, v in m.items() if k != "runners"} for m in maps],
               "summaries": summaries, "comparisons": comparisons, "notes": notes,
               "warthog_source": str(WARTHOG_CSV.relative_to(HERE.parent))}
    (args.out / "search.json").write_text(json.dumps(_jsonable(summary), indent=1) + "\n")
    print(md)
    print(f"\nwrote {args.out / 'search.md'}, search.json, search_rows.csv", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
