"""The MovingAI claim checker reports what the planners do on the sampled queries.

The node counts, lengths and turning points are deterministic, so every statistic built from them is
recomputed here from the planners and compared exactly; only the time ratios, which vary run to run, are
checked for sign and finiteness. The Markdown row is read back column by column.
"""

from __future__ import annotations

import math
import statistics

import numpy as np
import pytest

from ibjps import smooth
from ibjps.experiments.claims import check_map, markdown
from ibjps.grid.formats.scenarios import load_scenarios, map_for_scenarios
from ibjps.planner import Planner

PER_MAP, SMOOTH_EVERY = 24, 2


@pytest.fixture(scope="module")
def arena(movingai_dir):
    scen_path = movingai_dir / "dao" / "arena.map.scen"
    return scen_path, check_map(scen_path, per_map=PER_MAP, smooth_every=SMOOTH_EVERY)


def _expected(scen_path):
    """The claim statistics written out directly from the definitions in ibjps.experiments.claims."""
    scen = list(load_scenarios(scen_path))
    grid = map_for_scenarios(scen_path)
    planner = Planner(grid)
    picked = [scen[i] for i in np.linspace(0, len(scen) - 1, PER_MAP).astype(int)]
    a, a_first, b_nodes, c_len, c_turns, d_len = [], [], [], [], [], []
    c_holds, d_holds = [], []
    for sc in picked:
        if sc.start == sc.goal:
            continue
        jps = planner.plan(sc.start, sc.goal, "JPS")
        if not jps.found:
            continue
        bjps = planner.plan(sc.start, sc.goal, "BJPS")
        first = planner.plan(sc.start, sc.goal, "BJPS", meet="first")
        ihf = planner.plan(sc.start, sc.goal, "IHF-BJPS")
        ihfno = planner.plan(sc.start, sc.goal, "IHFNO-BJPS")
        a.append(bjps.jump_points / jps.jump_points)
        a_first.append(first.jump_points / jps.jump_points)
        b_nodes.append(ihf.jump_points / bjps.jump_points)
        c_len.append(ihfno.length / ihf.length)
        c_turns.append(ihfno.turning_points - ihf.turning_points)
        c_holds.append(ihfno.length < ihf.length - 1e-9 and ihfno.turning_points < ihf.turning_points)
        if len(a) % SMOOTH_EVERY == 1:  # every SMOOTH_EVERY-th query, starting with the first
            sp = smooth(ihfno, grid)
            d_len.append(sp.length_m / ihfno.length_m)
            d_holds.append(sp.corners_kept == 0)
    opt = [planner.plan(s.start, s.goal, "IHFNO-BJPS").length / s.optimal_length
           for s in [scen[i] for i in np.linspace(0, len(scen) - 1, min(PER_MAP, 50)).astype(int)]
           if s.optimal_length > 0]
    med = statistics.median
    return {
        "queries": len(a),
        "median": {"a": med(a), "a_first": med(a_first), "b_nodes": med(b_nodes), "c_len": med(c_len),
                   "c_turns": med(c_turns), "d_len": med(d_len)},
        "share": {"a": float(np.mean([x < 1 for x in a])), "a_first": float(np.mean([x < 1 for x in a_first])),
                  "c": float(np.mean(c_holds)), "d": float(np.mean(d_holds))},
        "ibjps_len_over_opt_median": med(opt), "ibjps_len_over_opt_max": max(opt),
    }


def test_deterministic_statistics_match_the_planners(arena):
    scen_path, r = arena
    exp = _expected(scen_path)
    assert r["map"] == "arena"
    assert r["queries"] == exp["queries"] >= 20
    for key, value in exp["median"].items():
        assert r["median"][key] == pytest.approx(value, rel=1e-12), key
    for key, value in exp["share"].items():
        assert r["share"][key] == pytest.approx(value, abs=1e-12), key
    assert r["ibjps_len_over_opt_median"] == pytest.approx(exp["ibjps_len_over_opt_median"], rel=1e-12)
    assert r["ibjps_len_over_opt_max"] == pytest.approx(exp["ibjps_len_over_opt_max"], rel=1e-12)
    # what the paper's claims rest on, on this map: pruning never lengthens, smoothing never lengthens
    assert r["median"]["c_len"] <= 1.0 and r["median"]["c_turns"] <= 0 and r["median"]["d_len"] <= 1.0
    # a pruned (any-angle) path can beat the 8-connected optimum by at most the factor cos(22.5 deg)
    assert r["ibjps_len_over_opt_median"] >= math.cos(math.pi / 8) - 1e-9


def test_time_ratios_are_measured(arena):
    _, r = arena
    for key in ("b_time", "e_time"):
        assert 0 < r["median"][key] < math.inf, key
    for key in ("b", "e"):
        assert r["share"][key] in {k / r["queries"] for k in range(r["queries"] + 1)}, key


def test_markdown_row_matches_the_result(arena):
    _, r = arena
    head, rule, row = markdown([r]).split("\n")
    columns = [c.strip() for c in head.strip("|").split("|")]
    cells = dict(zip(columns, (c.strip() for c in row.strip("|").split("|")), strict=True))
    assert rule.count("---") == len(columns)
    m, s = r["median"], r["share"]
    assert cells["map"] == "arena" and cells["queries"] == str(r["queries"])
    assert cells["(a) BJPS/JPS nodes"] == f"{m['a']:.2f}"
    assert cells["(a') first-meeting BJPS/JPS nodes"] == f"{m['a_first']:.2f}"
    assert cells["(b) IHF/BJPS nodes"] == f"{m['b_nodes']:.2f}"
    assert cells["(c) IHFNO/IHF length"] == f"{m['c_len']:.3f}"
    assert cells["turns change"] == f"{m['c_turns']:+.0f}"
    assert cells["(d) smoothed/unsmoothed length"] == f"{m['d_len']:.3f}"
    assert cells["all corners smoothed"] == f"{s['d']:.0%}"
    assert cells["(e) I-A*/I-BJPS time"] == f"{m['e_time']:.1f}"
    assert cells["I-BJPS length/opt median (max)"] == (
        f"{r['ibjps_len_over_opt_median']:.3f} ({r['ibjps_len_over_opt_max']:.2f})")
