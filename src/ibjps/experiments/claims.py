"""The paper's claims checked over many MovingAI scenarios, not just three hand-made maps.

(a) BJPS evaluates fewer nodes than JPS; (b) the improved heuristic (IHF-BJPS) cuts nodes and search time
against BJPS; (c) pruning (IHFNO-BJPS) shortens the path and removes inflexion points against IHF-BJPS;
(d) Bezier smoothing removes the turning points at a small length cost; (e) I-BJPS searches at least ten
times faster than the improved A* (I-A*).

For every claim and map: the share of queries where it holds and the median of the ratio it is about.
"nodes" is ``jump_points`` (distinct cells that entered an open list), as in :mod:`ibjps.experiments.paper`.
"""

from __future__ import annotations

import statistics
from pathlib import Path

import numpy as np

from ibjps.grid.formats.scenarios import load_scenarios, map_for_scenarios
from ibjps.path.smooth import smooth
from ibjps.planner import Planner

PLANNERS = {"JPS": {}, "BJPS": {}, "BJPS-first": {"meet": "first"}, "IHF-BJPS": {}, "IHFNO-BJPS": {},
            "I-A*": {}}


def _plan(planner, s, g, name):
    alg = "BJPS" if name == "BJPS-first" else name
    return planner.plan(s, g, alg, **PLANNERS[name])


def sample(scenarios, n: int):
    """``n`` scenarios spread evenly over the file (all buckets); all when ``n`` is 0 or larger."""
    items = list(scenarios)
    if n <= 0 or n >= len(items):
        return items
    return [items[i] for i in np.linspace(0, len(items) - 1, n).astype(int)]


def check_map(scen_path, per_map: int = 100, smooth_every: int = 4) -> dict:
    """Claim statistics for one ``.map.scen`` file."""
    scen = load_scenarios(scen_path)
    grid = map_for_scenarios(scen_path)
    planner = Planner(grid)
    ratios = {k: [] for k in ("a", "a_first", "b_nodes", "b_time", "c_len", "c_turns", "d_len", "e_time")}
    holds = {k: [] for k in ("a", "a_first", "b", "c", "d", "e")}
    for sc in sample(scen, per_map):
        if sc.start == sc.goal:
            continue
        r = {name: _plan(planner, sc.start, sc.goal, name) for name in PLANNERS}
        if not r["JPS"].found:
            continue
        ratios["a"].append(r["BJPS"].jump_points / r["JPS"].jump_points)
        ratios["a_first"].append(r["BJPS-first"].jump_points / r["JPS"].jump_points)
        holds["a"].append(r["BJPS"].jump_points < r["JPS"].jump_points)
        holds["a_first"].append(r["BJPS-first"].jump_points < r["JPS"].jump_points)
        ratios["b_nodes"].append(r["IHF-BJPS"].jump_points / r["BJPS"].jump_points)
        ratios["b_time"].append(r["IHF-BJPS"].search_time_s / r["BJPS"].search_time_s)
        holds["b"].append(r["IHF-BJPS"].jump_points < r["BJPS"].jump_points
                          and r["IHF-BJPS"].search_time_s < r["BJPS"].search_time_s)
        ratios["c_len"].append(r["IHFNO-BJPS"].length / r["IHF-BJPS"].length)
        ratios["c_turns"].append(r["IHFNO-BJPS"].turning_points - r["IHF-BJPS"].turning_points)
        holds["c"].append(r["IHFNO-BJPS"].length < r["IHF-BJPS"].length - 1e-9
                          and r["IHFNO-BJPS"].turning_points < r["IHF-BJPS"].turning_points)
        ratios["e_time"].append(r["I-A*"].search_time_s / r["IHFNO-BJPS"].search_time_s)
        holds["e"].append(r["I-A*"].search_time_s >= 10 * r["IHFNO-BJPS"].search_time_s)
        if len(ratios["a"]) % smooth_every == 1:
            sp = smooth(r["IHFNO-BJPS"], grid)
            ratios["d_len"].append(sp.length_m / r["IHFNO-BJPS"].length_m if r["IHFNO-BJPS"].length_m else 1.0)
            holds["d"].append(sp.corners_kept == 0)
    med = {k: (statistics.median(v) if v else float("nan")) for k, v in ratios.items()}
    share = {k: (float(np.mean(v)) if v else float("nan")) for k, v in holds.items()}
    ihf = [_plan(planner, s.start, s.goal, "IHFNO-BJPS").length / s.optimal_length
           for s in sample(scen, min(per_map, 50)) if s.optimal_length > 0]
    return {"map": Path(scen_path).name.replace(".map.scen", ""), "queries": len(ratios["a"]), "median": med,
            "share": share, "ibjps_len_over_opt_median": statistics.median(ihf) if ihf else float("nan"),
            "ibjps_len_over_opt_max": max(ihf) if ihf else float("nan")}


def markdown(results: list[dict]) -> str:
    head = ("| map | queries | (a) BJPS/JPS nodes | holds | (a') first-meeting BJPS/JPS nodes | holds | "
            "(b) IHF/BJPS nodes | IHF/BJPS time | holds | (c) IHFNO/IHF length | turns change | holds | "
            "(d) smoothed/unsmoothed length | all corners smoothed | (e) I-A*/I-BJPS time | >= 10x | "
            "I-BJPS length/opt median (max) |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in results:
        m, s = r["median"], r["share"]
        lines.append(
            f"| {r['map']} | {r['queries']} | {m['a']:.2f} | {s['a']:.0%} | {m['a_first']:.2f} | {s['a_first']:.0%} "
            f"| {m['b_nodes']:.2f} | {m['b_time']:.2f} | {s['b']:.0%} | {m['c_len']:.3f} | {m['c_turns']:+.0f} | "
            f"{s['c']:.0%} | {m['d_len']:.3f} | {s['d']:.0%} | {m['e_time']:.1f} | {s['e']:.0%} | "
            f"{r['ibjps_len_over_opt_median']:.3f} ({r['ibjps_len_over_opt_max']:.2f}) |")
    return "\n".join(lines)
