"""The planners against the MovingAI benchmark's optimal lengths, on every map of the shared development set.

Sampling: per ``.scen`` file, the problems are ordered by (bucket, line) and ``N_SAMPLE`` of them taken at
even steps (all of them when the file has fewer, as arena's 160), so short and long problems alike are in the
sample: every bucket when the file has at most ``N_SAMPLE`` buckets, evenly spaced ones otherwise. With one
reused :class:`~ibjps.Planner` per map, ``jps`` plans every sampled problem, ``bjps`` every
``BJPS_EVERY``-th and ``astar`` every ``ASTAR_EVERY``-th; every ``FRESH_EVERY``-th is also planned through
:func:`ibjps.plan` (a fresh Planner each time). The sparser samples keep this module near two minutes on a
2-core machine: on the 512x512 maps A* expands most free cells (~1 s a problem) and bjps records every cell
its jumps scan (several times the cost of jps); both are still spread over all difficulties.

Precision: a length must match the file's to the precision the file was *made* with. The files print

* ``%g`` (6 significant digits; dao, da2, maze, random, room, sc1), from lengths summed with
  ``float32(sqrt 2)``;
* ``%.8f`` (street), from lengths summed with ``sqrt 2 = 1.414213562``;
* ``%.2f`` (bg512).

(Checked on these files: re-summing our optimal paths with those constants reproduces every printed value.)
So the tolerance is half a unit of the last printed digit, plus the generator's constant's error times the
largest possible number of diagonal moves (``length / sqrt 2``), plus 1e-9 for our own sums.

Every path is checked cell by cell with :mod:`pathcheck`.
"""

from __future__ import annotations

import math
import re
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import ibjps
from conftest import MOVINGAI_DIR
from ibjps.grid.formats.scenarios import map_for_scenarios
from pathcheck import check_grid_path, segment_touches_blocked

pytestmark = pytest.mark.slow

#: problems sampled per map (all of them when the file has fewer)
N_SAMPLE = 200
#: of the sample, bjps plans every k-th problem, A* every k-th, fresh Planners every k-th (jps, bjps)
BJPS_EVERY = 1
ASTAR_EVERY = 1
FRESH_EVERY = 1
#: the weighted planners (ibjps, IHF-BJPS) plan every k-th problem, and every k-th of those gets the exact
#: (pure Python, slow) line-of-sight check of its pruned segments
WEIGHTED_EVERY = 2
LOS_EVERY = 4

WEIGHTED = ("ibjps", "IHF-BJPS")
SQRT2 = math.sqrt(2.0)
#: the value of sqrt 2 each print format's lengths were summed with (see the module docstring)
GENERATOR_SQRT2 = {"%.2f": SQRT2, "%.8f": 1.414213562, "%g": float(np.float32(SQRT2))}

SCEN_FILES = sorted(MOVINGAI_DIR.glob("*/*.map.scen"))


def _scen_id(path: Path) -> str:
    return f"{path.parent.name}/{path.name.removesuffix('.map.scen')}"


# ----------------------------------------------------------------------------- the printed precision
def _length_texts(scen_path: Path) -> dict[int, str]:
    """Line number -> the optimal length exactly as printed."""
    lines = scen_path.read_text().splitlines()
    return {i: line.split()[8] for i, line in enumerate(lines, start=1) if i > 1 and line.strip()}


def _print_format(texts) -> str:
    """``"%.2f"`` / ``"%.8f"`` when every length has that many decimals, ``"%g"`` for 6 significant digits."""
    decimals = {len(t.partition(".")[2]) for t in texts}
    if len(decimals) == 1 and f"%.{min(decimals)}f" in GENERATOR_SQRT2:
        return f"%.{min(decimals)}f"
    longest = max(len(re.sub(r"\D", "", t).lstrip("0").rstrip("0")) for t in texts)
    assert longest <= 6, f"lengths printed in an unknown format (decimals {sorted(decimals)})"
    return "%g"


def _tolerance(text: str, fmt: str) -> float:
    """Half a unit of the last printed digit + the generator's sqrt-2 error on every possible diagonal."""
    v = float(text)
    if fmt == "%g":
        half_unit = 0.5 * 10.0 ** (math.floor(math.log10(v)) - 5) if v > 0 else 0.0
    else:
        half_unit = 0.5 * 10.0 ** -int(fmt[2:-1])
    return half_unit + v / SQRT2 * abs(GENERATOR_SQRT2[fmt] - SQRT2) + 1e-9


@cache
def _problems(scen_path: Path):
    """(grid, sampled scenarios, their tolerances) of one file; cached for the module's tests."""
    scen = ibjps.load_scenarios(scen_path)
    grid = map_for_scenarios(scen)
    texts = _length_texts(scen_path)
    fmt = _print_format(texts.values())
    ordered = sorted(scen, key=lambda sc: (sc.bucket, sc.line))
    n = len(ordered)
    idx = np.unique(np.linspace(0, n - 1, min(N_SAMPLE, n)).round().astype(int))
    sample = [ordered[int(i)] for i in idx]
    return grid, sample, [_tolerance(texts[sc.line], fmt) for sc in sample]


# ----------------------------------------------------------------------------- the sample and the tolerances
def test_every_map_of_the_shared_set_is_covered(movingai_dir):
    """SOURCES.md lists the maps; each must have its scenario file here (so no map is silently skipped)."""
    listed = set(re.findall(r"\| `([\w./-]+\.map)` \|", (movingai_dir / "SOURCES.md").read_text()))
    assert len(listed) >= 13
    assert {f"{p.parent.name}/{p.name.removesuffix('.scen')}" for p in SCEN_FILES} == listed


@pytest.mark.parametrize("scen_path", SCEN_FILES, ids=_scen_id)
def test_sample_spreads_over_all_buckets(movingai_dir, scen_path):
    scen = ibjps.load_scenarios(scen_path)
    _, sample, tol = _problems(scen_path)
    assert len(sample) == min(N_SAMPLE, len(scen)) == len({sc.line for sc in sample})
    buckets = sorted({sc.bucket for sc in scen})
    got = sorted({sc.bucket for sc in sample})
    if len(buckets) <= N_SAMPLE:
        assert got == buckets
    else:  # more buckets than samples: the first and the last, at even steps between
        assert got[0] == buckets[0] and got[-1] == buckets[-1]
        assert max(np.diff(got)) <= 2 * math.ceil(len(buckets) / N_SAMPLE)
    assert max(tol) < 0.006


def test_tolerance_model():
    f32 = float(np.float32(SQRT2))
    assert _print_format(["1.41421", "4.24264", "3", "123.457"]) == "%g"
    assert _print_format(["1.41", "4.24", "3.00"]) == "%.2f"
    assert _print_format(["1.41421356", "3.00000000"]) == "%.8f"
    assert _tolerance("1.41421", "%g") == pytest.approx(5e-6 + (SQRT2 - f32) / SQRT2 * 1.41421, abs=2e-9)
    assert _tolerance("123.457", "%g") == pytest.approx(5e-4 + (SQRT2 - f32) / SQRT2 * 123.457, abs=2e-9)
    assert _tolerance("2.83", "%.2f") == pytest.approx(0.005, abs=2e-9)
    assert 5e-9 < _tolerance("755.91082153", "%.8f") < 3e-7
    # the street files: a path of 75 diagonal moves, summed with the generator's constant and printed with
    # 8 decimals, is within the tolerance of the exact length (and would not be with half a unit alone)
    printed = f"{75 * 1.414213562:.8f}"
    assert abs(75 * SQRT2 - float(printed)) <= _tolerance(printed, "%.8f")
    assert abs(75 * SQRT2 - float(printed)) > 0.5e-8


# ----------------------------------------------------------------------------- optimal planners
def _check_optimal(grid, sc, tol, res, alg):
    where = f"{alg} line {sc.line}: {sc.start} -> {sc.goal}"
    assert res.found, where
    assert res.guaranteed_optimal, where
    assert abs(res.length - sc.optimal_length) <= tol, f"{where}: {res.length!r} != {sc.optimal_length}"
    assert check_grid_path(grid.blocked, res.waypoints, sc.start, sc.goal) == pytest.approx(res.length, abs=1e-9)


@pytest.mark.parametrize("scen_path", SCEN_FILES, ids=_scen_id)
def test_optimal_lengths_with_a_reused_planner(movingai_dir, scen_path):
    grid, sample, tol = _problems(scen_path)
    planner = ibjps.Planner(grid)
    for k, (sc, t) in enumerate(zip(sample, tol, strict=True)):
        algs = ("jps",) + (("bjps",) if k % BJPS_EVERY == 0 else ()) + (("astar",) if k % ASTAR_EVERY == 0 else ())
        for alg in algs:
            _check_optimal(grid, sc, t, planner.plan(sc.start, sc.goal, alg), alg)


@pytest.mark.parametrize("scen_path", SCEN_FILES, ids=_scen_id)
def test_optimal_lengths_with_fresh_planners(movingai_dir, scen_path):
    grid, sample, tol = _problems(scen_path)
    for k in range(0, len(sample), FRESH_EVERY):
        sc = sample[k]
        for alg in ("jps", "bjps"):
            _check_optimal(grid, sc, tol[k], ibjps.plan(grid, sc.start, sc.goal, alg), alg)


# ----------------------------------------------------------------------------- the paper's weighted planners
@pytest.mark.parametrize("scen_path", SCEN_FILES, ids=_scen_id)
def test_weighted_planners_give_valid_paths(movingai_dir, scen_path):
    grid, sample, tol = _problems(scen_path)
    planner = ibjps.Planner(grid)
    for k in range(0, len(sample), WEIGHTED_EVERY):
        sc = sample[k]
        for alg in WEIGHTED:
            res = planner.plan(sc.start, sc.goal, alg)
            where = f"{alg} line {sc.line}: {sc.start} -> {sc.goal}"
            assert res.found, where
            assert not res.guaranteed_optimal, where
            raw = check_grid_path(grid.blocked, res.raw_waypoints, sc.start, sc.goal)
            assert raw == pytest.approx(res.raw_length, abs=1e-9), where
            assert raw >= sc.optimal_length - tol[k], where  # never shorter than the grid optimum
            assert res.length <= raw + 1e-9, where  # pruning never lengthens
            assert tuple(res.waypoints[0]) == sc.start and tuple(res.waypoints[-1]) == sc.goal, where
            if res.options["prune"] and (k // WEIGHTED_EVERY) % LOS_EVERY == 0:
                for a, b in zip(res.waypoints[:-1], res.waypoints[1:], strict=True):
                    assert not segment_touches_blocked(grid.blocked, a, b), f"{where}: {a} -> {b}"
