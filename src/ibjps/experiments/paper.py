"""The paper's Tables 1-3 and Figs. 8-11 and 13 on the bundled maps, by one call (``ibjps paper``).

Definitions (stated once; the tables say them again):

* **nodes**: ``PlanResult.jump_points``, the distinct cells that entered an open list -- for the JPS family
  the jump points, for A* every generated cell. This is how we read the paper's "number of (evaluation)
  nodes"; ``expanded`` (nodes taken off an open list) is reported beside it.
* **turning points**: interior waypoints where the direction changes (the paper's inflexion points).
  After smoothing, **curve smoothing points** = corners replaced by a Bezier curve (``corners_smoothed``).
* **length**: metres along the path (the bundled maps are 1 m per cell); after smoothing, along the curve.
* **search time**: median over ``repeats`` runs after one warm-up run; compiled search only (no JIT, no
  map loading); for smoothed rows the median of search + smoothing.
* **I-A\\***: the improved A* of Table 3 -- A* with the same dynamic weight (Eq. 5, Euclidean), the same
  pruning and the same Bezier smoothing as I-BJPS (preset ``I-A*``).
* Extra columns the paper lacks: ``/opt`` = length / optimal 8-connected length (our ``astar``, which the
  tests check against scipy's Dijkstra), ``/any`` = length / any-angle shortest length
  (:mod:`ibjps.path.anyangle`). Weighted planners are never optimal; pruned and smoothed paths may beat the
  8-connected optimum but never the any-angle one.
"""

from __future__ import annotations

import csv
import json
import statistics
import time
from pathlib import Path

from ibjps import maps
from ibjps.path.anyangle import AnyAngleOracle
from ibjps.path.smooth import smooth
from ibjps.planner import Planner
from ibjps.viz.paths import save_plan_panels
from ibjps.viz.smoothing import save_smoothing_png

TABLE1_ALGORITHMS = ("JPS", "BJPS", "IHF-BJPS", "IHFNO-BJPS")
DEFAULT_MAPS = ("complex30", "complex50", "complex80")
SMOOTH_MAPS = ("complex30", "complex50")  # the paper's Tables 2 and 3 use the 30x30 and 50x50 maps

#: The paper's own numbers (Tables 1-3), printed beside ours. Times are MATLAB R2019a on an i5-9400H:
#: not comparable with ours in absolute terms. Table 2's 30x30 row reports 48 nodes / 9 turning points
#: while Table 1 reports 69 / 9 for the same planner; the paper does not explain the difference.
PAPER = {
    "table1": [
        ("complex30", "JPS", 496, 12, 43.36, 0.594), ("complex30", "BJPS", 103, 10, 43.36, 0.503),
        ("complex30", "IHF-BJPS", 132, 11, 43.22, 0.452), ("complex30", "IHFNO-BJPS", 69, 9, 42.56, 0.439),
        ("complex50", "JPS", 1384, 12, 73.397, 1.659), ("complex50", "BJPS", 316, 12, 73.397, 0.946),
        ("complex50", "IHF-BJPS", 229, 12, 73.316, 0.698), ("complex50", "IHFNO-BJPS", 120, 9, 70.868, 0.592),
        ("complex80", "JPS", 2051, 13, 118.166, 1.553), ("complex80", "BJPS", 580, 18, 118.752, 1.482),
        ("complex80", "IHF-BJPS", 148, 15, 116.269, 0.551), ("complex80", "IHFNO-BJPS", 120, 10, 113.434, 0.454),
    ],
    "table2": [
        ("complex30", "I-BJPS", 48, 9, 45.8596, 0.367), ("complex30", "I-BJPS + Bezier", 48, 9, 45.9346, 0.394),
        ("complex50", "I-BJPS", 79, 16, 75.4664, 0.467), ("complex50", "I-BJPS + Bezier", 79, 16, 75.5434, 0.498),
    ],
    "table3": [
        ("complex30", "I-A*", 441, 8, 44.6985, 4.681), ("complex30", "I-BJPS", 44, 10, 43.9443, 0.394),
        ("complex50", "I-A*", 950, 14, 74.2685, 15.029), ("complex50", "I-BJPS", 69, 11, 73.6192, 0.498),
    ],
}
PAPER_COLUMNS = ("map", "algorithm", "nodes", "turning points", "length m", "time s")


def _timed(planner, start, goal, algorithm, repeats, **options):
    """The result of one run and the median search time over ``repeats`` more runs (after a warm-up)."""
    res = planner.plan(start, goal, algorithm, **options)
    times = [planner.plan(start, goal, algorithm, **options).search_time_s for _ in range(repeats)]
    return res, statistics.median(times)


def _timed_smooth(planner, grid, start, goal, algorithm, repeats):
    """(result, smoothed path, median search + smoothing time, median search time)."""
    res = planner.plan(start, goal, algorithm)
    sp = smooth(res, grid)
    totals, searches = [], []
    for _ in range(repeats):
        r = planner.plan(start, goal, algorithm)
        t0 = time.perf_counter()
        smooth(r, grid)
        totals.append(r.search_time_s + time.perf_counter() - t0)
        searches.append(r.search_time_s)
    return res, sp, statistics.median(totals), statistics.median(searches)


def _row(table, name, label, res, length_m, seconds, optimum, any_angle, turning=None, curve=None, search=None):
    return {
        "table": table, "map": name, "algorithm": label,
        "nodes": res.jump_points, "expanded": res.nodes_expanded,
        "turning points": res.turning_points if turning is None else turning,
        "curve smoothing points": curve,
        "length m": round(length_m, 4), "time s": seconds, "search s": seconds if search is None else search,
        "/opt": round(length_m / optimum, 4) if optimum else None,
        "/any": round(length_m / any_angle, 4) if any_angle else None,
        "optimal guaranteed": bool(res.guaranteed_optimal) and curve is None,
    }


def run_paper(map_names=DEFAULT_MAPS, repeats: int = 20) -> list[dict]:
    """All rows of Tables 1-3 (as dicts) on the named bundled maps."""
    rows = []
    for name in map_names:
        grid = maps.bundled(name)
        start, goal = maps.default_query(name)
        res_m = grid.resolution
        planner = Planner(grid)
        optimum = planner.plan(start, goal, "astar").length_m
        any_angle = AnyAngleOracle(grid).length(start, goal) * res_m
        for alg in TABLE1_ALGORITHMS:
            res, t = _timed(planner, start, goal, alg, repeats)
            rows.append(_row("table1", name, alg, res, res.length_m, t, optimum, any_angle))
        # the paper's own BJPS rule: stop at the first meeting of the two searches (not optimal)
        res, t = _timed(planner, start, goal, "BJPS", repeats, meet="first")
        rows.append(_row("table1", name, "BJPS (first meeting)", res, res.length_m, t, optimum, any_angle))
        if name not in SMOOTH_MAPS:
            continue
        res, sp, t_s, t = _timed_smooth(planner, grid, start, goal, "ibjps", repeats)
        rows.append(_row("table2", name, "I-BJPS", res, res.length_m, t, optimum, any_angle))
        rows.append(_row("table2", name, "I-BJPS + Bezier", res, sp.length_m, t_s, optimum, any_angle,
                         turning=sp.corners_kept, curve=sp.corners_smoothed, search=t))
        for alg, label in (("I-A*", "I-A* + Bezier"), ("ibjps", "I-BJPS + Bezier")):
            res, sp, t_s, t = _timed_smooth(planner, grid, start, goal, alg, repeats)
            rows.append(_row("table3", name, label, res, sp.length_m, t_s, optimum, any_angle,
                             turning=res.turning_points, curve=sp.corners_smoothed, search=t))
    return rows


COLUMNS = ("map", "algorithm", "nodes", "expanded", "turning points", "curve smoothing points", "length m",
           "time s", "search s", "/opt", "/any", "optimal guaranteed")
TITLES = {
    "table1": "Table 1: JPS, BJPS, IHF-BJPS, IHFNO-BJPS (plus the paper's first-meeting BJPS rule)",
    "table2": "Table 2: I-BJPS before and after Bezier smoothing",
    "table3": "Table 3: improved A* (I-A*: A* + Eq. 5 weight + pruning + smoothing) against I-BJPS",
}


def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 0.01 else f"{value:.4g}"
    return str(value)


def markdown(rows: list[dict], repeats: int) -> str:
    out = ["# The paper's tables, reproduced on the bundled maps", "",
           "nodes = distinct cells that entered an open list (jump points for JPS); expanded = nodes taken off "
           "an open list; time = median time (s) over "
           f"{repeats} runs after a warm-up of the compiled search, plus smoothing for smoothed rows; "
           "search = the search alone; turning points of a smoothed row = corners left sharp; "
           "/opt = length / optimal 8-connected length; /any = length / any-angle shortest length. "
           "Ours: Python + numba on this machine; the paper's: MATLAB on an i5-9400H -- compare ratios, "
           "not absolute times.", ""]
    for table in ("table1", "table2", "table3"):
        sel = [r for r in rows if r["table"] == table]
        if not sel:
            continue
        out += [f"## {TITLES[table]}", "", "| " + " | ".join(COLUMNS) + " |",
                "|" + "---|" * len(COLUMNS)]
        out += ["| " + " | ".join(_fmt(r[c]) for c in COLUMNS) + " |" for r in sel]
        maps_here = {r["map"] for r in sel}
        out += ["", "The paper's numbers:", "", "| " + " | ".join(PAPER_COLUMNS) + " |",
                "|" + "---|" * len(PAPER_COLUMNS)]
        out += ["| " + " | ".join(_fmt(v) for v in p) + " |" for p in PAPER[table] if p[0] in maps_here]
        out.append("")
    return "\n".join(out)


def write_outputs(rows: list[dict], out_dir, repeats: int) -> list[Path]:
    """Write paper-tables.md/.csv/.json into ``out_dir``; returns the paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    md = out_dir / "paper-tables.md"
    md.write_text(markdown(rows, repeats) + "\n")
    js = out_dir / "paper-tables.json"
    js.write_text(json.dumps({"repeats": repeats, "rows": rows, "paper": PAPER}, indent=2) + "\n")
    cs = out_dir / "paper-tables.csv"
    with cs.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["table", *COLUMNS])
        w.writeheader()
        w.writerows(rows)
    return [md, cs, js]


def write_figures(out_dir, map_names=DEFAULT_MAPS) -> list[Path]:
    """Figs. 8-10 (four planners per map), Fig. 11 (before/after smoothing) and Fig. 13 (I-A* visited cells
    against I-BJPS jump points) as PNG files."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    fig_no = {"complex30": 8, "complex50": 9, "complex80": 10}
    for name in map_names:
        grid = maps.bundled(name)
        start, goal = maps.default_query(name)
        planner = Planner(grid)
        results = [planner.plan(start, goal, alg) for alg in TABLE1_ALGORITHMS]
        titles = [f"({chr(97 + k)}) {r.algorithm}: {r.length_m:.2f} m, {r.jump_points} nodes, "
                  f"{r.turning_points} turns" for k, r in enumerate(results)]
        label = f"fig{fig_no[name]}" if name in fig_no else "fig"
        written.append(save_plan_panels(grid, results, out_dir / f"{label}-{name}-planners.png", titles=titles))
        if name in SMOOTH_MAPS:
            res = planner.plan(start, goal, "ibjps")
            written.append(save_smoothing_png(grid, res, smooth(res, grid), out_dir / f"fig11-{name}-bezier.png"))
            pair = [planner.plan(start, goal, "I-A*"), res]
            titles = [f"(a) I-A*: {pair[0].jump_points} visited cells, {pair[0].length_m:.2f} m",
                      f"(b) I-BJPS: {pair[1].jump_points} jump points, {pair[1].length_m:.2f} m"]
            written.append(save_plan_panels(grid, pair, out_dir / f"fig13-{name}-astar-vs-ibjps.png",
                                            titles=titles))
    return written
