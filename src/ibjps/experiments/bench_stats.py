"""What a benchmark's rows add up to: per map and planner statistics, speed-ups over a baseline, and the
Markdown summary tables built from them (a new statistic and its column change together)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ibjps.experiments.bench_chunks import Row
from ibjps.search.presets import resolve

__all__ = ["describe_problem", "markdown", "speedup_pairs", "speedups", "summarise"]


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


def markdown(result, max_problems: int = 50) -> str:
    """The Markdown summary of ``result`` (a :class:`~ibjps.experiments.bench.BenchResult`): run facts, one row
    per map and planner, speed-ups, problems."""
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
