"""``ibjps bench`` and ibjps.experiments.bench: the path check, tolerances, filters, mismatch detection, outputs,
no overwrite, user errors. Small limits: the whole module runs in seconds once the kernels are cached."""

from __future__ import annotations

import csv
import json
import math
import shutil
import sys

import numpy as np
import pytest

import ibjps
from clihelp import assert_user_error, run
from ibjps.experiments import bench
from ibjps.experiments._deps import MissingDependencyError, require
from ibjps.path.validity import check_cells, densify


# ----------------------------------------------------------------------------- the independent path check
def _open(h=4, w=4):
    return np.zeros((h, w), dtype=bool)


def test_check_cells_accepts_a_valid_path_and_measures_it():
    c = check_cells(_open(), [(0, 0), (1, 1), (2, 1), (3, 2)], (0, 0), (3, 2))
    assert c.valid and c.reason == ""
    assert c.length == pytest.approx(1 + 2 * math.sqrt(2))


@pytest.mark.parametrize(("cells", "blocked_cells", "fragment"), [
    ([(0, 0), (1, 1)], [(1, 0)], "corner cut"),  # one cardinal cell beside the diagonal blocked
    ([(0, 0), (1, 0), (2, 0)], [(1, 0)], "blocked"),
    ([(0, 0), (2, 0)], [], "not to a neighbour"),
    ([(0, 0), (1, 0), (1, 0), (2, 0)], [], "not to a neighbour"),  # a repeated cell is no step
    ([(1, 0), (2, 0)], [], "starts at"),
    ([(0, 0), (1, 0)], [], "ends at"),
    ([(0, 0), (-1, 0), (0, 0), (1, 0), (2, 0)], [], "off the map"),
    ([], [], "empty"),
])
def test_check_cells_catches_broken_paths(cells, blocked_cells, fragment):
    grid = _open()
    for x, y in blocked_cells:
        grid[y, x] = True
    c = check_cells(grid, cells, (0, 0), (2, 0) if fragment != "corner cut" else (1, 1))
    assert not c.valid
    assert fragment in c.reason


def test_check_cells_corner_rule_follows_the_model():
    grid = _open()
    grid[0, 1] = True  # (1, 0) blocked: (0,0)->(1,1) passes one blocked corner cell
    assert not check_cells(grid, [(0, 0), (1, 1)], (0, 0), (1, 1))
    assert check_cells(grid, [(0, 0), (1, 1)], (0, 0), (1, 1), corner_cutting=True)
    grid[1, 0] = True  # both blocked: illegal either way
    assert not check_cells(grid, [(0, 0), (1, 1)], (0, 0), (1, 1), corner_cutting=True)


def test_check_cells_catches_a_planner_path_made_invalid():
    grid = ibjps.maps.bundled("complex30")
    start, goal = ibjps.maps.default_query("complex30")
    res = ibjps.plan(grid, start, goal, "jps")
    cells = res.cells()
    assert check_cells(grid.blocked, cells, start, goal).length == pytest.approx(res.length)
    broken = cells.copy()
    k = len(broken) // 2
    blocked = np.argwhere(grid.blocked)[0]  # (row, col) of some obstacle
    broken[k] = (blocked[1], blocked[0])
    assert not check_cells(grid.blocked, broken, start, goal)
    assert not check_cells(grid.blocked, np.delete(cells, k, axis=0), start, goal)  # a gap in the path


def test_densify_expands_runs_and_leaves_other_jumps():
    assert densify([(0, 0), (3, 0), (1, 2)]).tolist() == [[0, 0], [1, 0], [2, 0], [3, 0], [2, 1], [1, 2]]
    assert densify([(0, 0), (2, 1)]).tolist() == [[0, 0], [2, 1]]


# ----------------------------------------------------------------------------- tolerances and filters
def test_length_tolerances_follow_the_printed_precision(movingai_dir):
    dao = bench.length_tolerances(movingai_dir / "dao" / "arena.map.scen")  # %g, 6 significant digits
    assert dao[2] == pytest.approx(5e-6, rel=0.01)  # "1"
    assert 5e-6 < dao[4] < 6e-6  # "3.41421"
    bg = bench.length_tolerances(movingai_dir / "bg512" / "AR0011SR.map.scen")  # %.2f
    assert bg[2] == pytest.approx(0.005, rel=0.01)
    street = bench.length_tolerances(movingai_dir / "street" / "Berlin_0_256.map.scen")  # %.8f
    assert all(bench.REL_TOL * 2 * 0.99 <= street[i] for i in (2, 3))
    assert max(street.values()) < 1e-3
    assert all(t >= bench.REL_TOL * 1.0 for t in dao.values())


def test_parse_buckets():
    assert bench.parse_buckets("0-3,7") == ((0, 3), (7, 7))
    assert bench.parse_buckets(" ") is None
    lo, hi = bench.parse_buckets("5-")[0]
    assert lo == 5 and hi > 10**9
    for bad in ("3-1", "a", "1-b", "-2-3"):
        with pytest.raises(bench.BenchError, match="bad bucket range"):
            bench.parse_buckets(bad)


def _lines(spec):
    return [[q.line for q in job.queries] for job in bench.select(spec)]


def test_filters_buckets_limit_and_seed(movingai_dir):
    scen = movingai_dir / "dao" / "den011d.map.scen"
    everything = ibjps.load_scenarios(scen)
    spec = bench.BenchSpec(inputs=(str(scen),), buckets=((2, 4), (10, 10)))
    (lines,) = _lines(spec)
    want = [sc.line for sc in everything if 2 <= sc.bucket <= 4 or sc.bucket == 10]
    assert lines == want

    (spread,) = _lines(bench.BenchSpec(inputs=(str(scen),), limit=12))
    assert len(spread) == 12 == len(set(spread))
    buckets = {everything[ln - 2].bucket for ln in spread}
    assert min(buckets) == min(sc.bucket for sc in everything) and max(buckets) == max(sc.bucket for sc in everything)

    (a,) = _lines(bench.BenchSpec(inputs=(str(scen),), limit=12, seed=1))
    (b,) = _lines(bench.BenchSpec(inputs=(str(scen),), limit=12, seed=1))
    (c,) = _lines(bench.BenchSpec(inputs=(str(scen),), limit=12, seed=2))
    assert a == b != c and len(a) == 12 and a == sorted(a)


def test_directories_are_searched_recursively(movingai_dir):
    jobs = bench.select(bench.BenchSpec(inputs=(str(movingai_dir),), limit=1))
    assert len(jobs) == len(list(movingai_dir.glob("*/*.map.scen"))) == 13
    assert all(len(j.queries) == 1 for j in jobs)


def test_chunks_never_span_two_maps(movingai_dir):
    spec = bench.BenchSpec(inputs=(str(movingai_dir / "dao"),), limit=50, chunk_size=20, workers=2)
    chunks = bench.prepare(spec)
    assert [len(c.queries) for c in chunks] == [16, 17, 17, 16, 17, 17]
    assert all(len({q.map_name for q in c.queries}) == 1 for c in chunks)
    assert [c.index for c in chunks] == list(range(len(chunks)))


# ----------------------------------------------------------------------------- a run, its outputs and its checks
@pytest.fixture()
def wrong_scen(tmp_path, movingai_dir):
    """A copy of arena with 6 of its scenarios; line 4's optimal length is wrong (3.41421 -> 4.5)."""
    shutil.copy(movingai_dir / "dao" / "arena.map", tmp_path / "arena.map")
    lines = (movingai_dir / "dao" / "arena.map.scen").read_text().splitlines()
    keep = [lines[0], *lines[1:4], *lines[-3:]]
    words = keep[3].split("\t")
    assert words[-1] == "3.41421"
    keep[3] = "\t".join([*words[:-1], "4.5"])
    path = tmp_path / "arena.map.scen"
    path.write_text("\n".join(keep) + "\n")
    return path


def test_a_wrong_optimal_length_is_reported_and_exits_1(capsys, tmp_path, wrong_scen):
    out_dir = tmp_path / "out"
    code, out, err = run(capsys, "bench", wrong_scen, "-a", "jps,ibjps", "--out", out_dir, "--quiet")
    assert code == 1
    problems = [ln for ln in out.splitlines() if ln.startswith("problem:")]
    assert len(problems) == 1, out
    assert f"{wrong_scen}:4" in problems[0] and "arena" in problems[0] and "jps" in problems[0]
    assert "3.414214" in problems[0] and "4.500000" in problems[0]
    assert err == ""  # --quiet: no progress bar
    with open(out_dir / "bench.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6 * 2
    bad = [r for r in rows if r["optimal_ok"] == "False"]
    assert [(r["scen_line"], r["algorithm"]) for r in bad] == [("4", "jps")]
    # the weighted planner is never held to the optimum: its rows carry a ratio instead
    assert {r["optimal_ok"] for r in rows if r["algorithm"] == "ibjps"} == {""}
    assert all(float(r["ratio"]) > 0 for r in rows)
    summary = (out_dir / "summary.md").read_text()
    assert "1 of our rows" in summary and f"{wrong_scen}:4" in summary


def test_outputs_are_written_and_parse(capsys, tmp_path, movingai_dir):
    out_dir = tmp_path / "out"
    code, out, err = run(capsys, "bench", movingai_dir / "dao", "-a", "astar,jps,bjps,ibjps", "--limit", "8",
                         "--repeats", "2", "--out", out_dir)
    assert code == 0, out + err
    assert "all paths valid" in out and "| den011d | jps |" in out
    assert "ibjps bench" in err  # the progress bar is on stderr
    with open(out_dir / "bench.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 * 8 * 4
    assert set(rows[0]) == set(bench.ROW_FIELDS)
    assert {r["valid"] for r in rows} == {"True"}
    doc = json.loads((out_dir / "bench.json").read_text())
    assert len(doc["rows"]) == len(rows) and doc["meta"]["queries"] == 16 and doc["problems"] == []
    assert doc["speedup_baseline"] == "astar"
    assert {(s["map"], s["algorithm"]) for s in doc["summary"]} >= {("arena", "jps"), ("(all)", "ibjps")}
    md = (out_dir / "summary.md").read_text()
    assert "## Per map and planner" in md and "## Speed-up over astar" in md
    for png in ("time_vs_length.png", "speedup.png"):
        data = (out_dir / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and 5_000 < len(data) < 200_000


def test_existing_results_are_not_overwritten(capsys, tmp_path, movingai_dir):
    out_dir = tmp_path / "out"
    scen = movingai_dir / "dao" / "arena.map.scen"
    assert run(capsys, "bench", scen, "--limit", "3", "--out", out_dir, "-q", "--no-plots")[0] == 0
    before = (out_dir / "bench.csv").read_text()
    code, _, err = run(capsys, "bench", scen, "--limit", "4", "--out", out_dir, "-q")
    assert_user_error(code, err, "bench.csv", "--overwrite")
    assert (out_dir / "bench.csv").read_text() == before
    assert run(capsys, "bench", scen, "--limit", "4", "--out", out_dir, "-q", "--overwrite")[0] == 0
    assert len((out_dir / "bench.csv").read_text().splitlines()) == 1 + 4


def test_peers_on_the_same_queries(tmp_path, movingai_dir):
    pytest.importorskip("tcod")
    pytest.importorskip("pyastar2d")
    spec = bench.BenchSpec(inputs=(str(movingai_dir / "dao" / "den011d.map.scen"),), algorithms=("jps",),
                           limit=10, peers=("tcod", "pyastar2d"), peer_limit=6)
    result = bench.run(spec)
    by = {}
    for r in result.rows:
        by.setdefault(r.algorithm, []).append(r)
    assert len(by["jps"]) == 10 and len(by["tcod"]) == len(by["pyastar2d"]) == 6
    assert all(r.valid and r.optimal_ok for r in by["tcod"])  # no-corner-cut graph: optimal under our model
    assert any(not r.valid for r in by["pyastar2d"])  # it cuts corners: reported as it is
    assert result.problems == [] and result.peer_problems  # peers' problems are not ours
    assert "Peers:" in bench.markdown(result)


# ----------------------------------------------------------------------------- user errors
def test_cli_errors(capsys, tmp_path, movingai_dir):
    scen = movingai_dir / "dao" / "arena.map.scen"
    empty = tmp_path / "empty"
    empty.mkdir()
    out = ["--out", tmp_path / "o", "-q"]
    cases = [
        ([empty], "no .scen file"),
        ([tmp_path / "nope"], "no such file"),
        ([scen, "-a", "jps,foo"], "unknown algorithm 'foo'"),
        ([scen, "--buckets", "5-2"], "bad bucket range"),
        ([scen, "--seed", "3"], "--limit"),
        ([scen, "--limit", "0"], "--limit"),
        ([scen, "--peers", "nosuch"], "unknown peer 'nosuch'"),
        ([scen, "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "not allowed with"),
        ([scen, "--buckets", "900-"], "no scenario is left"),
    ]
    for argv, fragment in cases:
        code, _, err = run(capsys, "bench", *argv, *out)
        assert_user_error(code, err, fragment)
    assert not (tmp_path / "o").exists()


def test_missing_map_file_is_a_user_error(capsys, tmp_path, movingai_dir):
    scen = tmp_path / "arena.map.scen"
    shutil.copy(movingai_dir / "dao" / "arena.map.scen", scen)
    code, _, err = run(capsys, "bench", tmp_path, "--out", tmp_path / "o", "-q")
    assert_user_error(code, err, "arena.map", "map file not found", str(scen))


def test_missing_optional_packages_are_clear_errors(capsys, tmp_path, monkeypatch, movingai_dir):
    with pytest.raises(MissingDependencyError, match="pip install"):
        require("ibjps_no_such_module", "a test", "pip install it")
    scen = movingai_dir / "dao" / "arena.map.scen"
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    code, _, err = run(capsys, "bench", scen, "--limit", "2", "--scheduler", "tcp://127.0.0.1:1", "--out",
                       tmp_path / "o", "-q")
    assert_user_error(code, err, "distributed", "ibjps[distributed]")
    monkeypatch.setitem(sys.modules, "python_motion_planning", None)
    code, _, err = run(capsys, "bench", scen, "--limit", "2", "--peers", "pmp", "--out", tmp_path / "o", "-q")
    assert_user_error(code, err, "python_motion_planning", "bench-pmp")


def test_speedups_compare_like_with_like():
    def row(alg, kind, time_s, wall_s, line=2):
        return bench.Row(map="m", scen_file="m.map.scen", scen_line=line, bucket=0, start_x=0, start_y=0, goal_x=1,
                         goal_y=0, optimal_length=1.0, tolerance=1e-6, algorithm=alg, kind=kind,
                         optimal_claimed=True, found=True, length=1.0, ratio=1.0, valid=True, reason="",
                         optimal_ok=True, expansions=None, generated=None, time_s=time_s, wall_s=wall_s)

    rows = [row("jps", "ours", 10.0, 20.0), row("astar", "ours", 30.0, 40.0), row("tcod", "peer", 80.0, 80.0),
            row("jps", "ours", 1.0, 2.0, line=3)]  # a query astar did not run: left out
    baseline, sp = bench.speedups(rows)
    assert baseline == "astar"
    got = {s["algorithm"]: (s["queries"], s["speedup"]) for s in sp}
    assert got == {"jps": (1, 3.0), "tcod": (1, 0.5)}  # ours by search time; the peer against astar's whole call
    assert bench.speedups([r for r in rows if r.algorithm != "astar"])[0] == "jps"
