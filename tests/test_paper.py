"""The paper's tables come from real runs: right rows and columns, numbers consistent with each other."""

from __future__ import annotations

import json

import pytest

from ibjps import maps
from ibjps.experiments import paper


@pytest.fixture(scope="module")
def rows():
    return paper.run_paper(("complex30", "complex50"), repeats=2)


def by(rows, table, name, alg):
    (r,) = [r for r in rows if r["table"] == table and r["map"] == name and r["algorithm"] == alg]
    return r


def test_rows_and_columns(rows):
    for name in ("complex30", "complex50"):
        for alg in (*paper.TABLE1_ALGORITHMS, "BJPS (first meeting)"):
            by(rows, "table1", name, alg)
        by(rows, "table2", name, "I-BJPS")
        by(rows, "table2", name, "I-BJPS + Bezier")
        by(rows, "table3", name, "I-A* + Bezier")
        by(rows, "table3", name, "I-BJPS + Bezier")
    assert all(set(paper.COLUMNS) <= set(r) for r in rows)


def test_numbers_agree_with_the_planners(rows):
    for name in ("complex30", "complex50"):
        jps, bjps = by(rows, "table1", name, "JPS"), by(rows, "table1", name, "BJPS")
        ihf, ihfno = by(rows, "table1", name, "IHF-BJPS"), by(rows, "table1", name, "IHFNO-BJPS")
        # the optimal planners are optimal; pruning never lengthens; the any-angle bound holds
        assert jps["/opt"] == pytest.approx(1.0) and bjps["/opt"] == pytest.approx(1.0)
        assert jps["optimal guaranteed"] and not ihf["optimal guaranteed"]
        assert ihfno["length m"] <= ihf["length m"] + 1e-9
        assert ihfno["turning points"] <= ihf["turning points"]
        assert ihf["nodes"] == ihfno["nodes"]  # pruning is post-processing: same search
        for r in rows:
            if r["map"] == name:
                assert r["/any"] >= 1.0 - 1e-9
                assert r["time s"] > 0 and r["nodes"] > 0
        before, after = by(rows, "table2", name, "I-BJPS"), by(rows, "table2", name, "I-BJPS + Bezier")
        assert after["nodes"] == before["nodes"]
        assert after["length m"] <= before["length m"] + 1e-9  # a Bezier corner is shorter than its legs
        assert after["curve smoothing points"] + after["turning points"] == before["turning points"]
        # the table's numbers are those of a direct call
        grid = maps.bundled(name)
        res = paper.Planner(grid).plan(*maps.default_query(name), "JPS")
        assert jps["nodes"] == res.jump_points and jps["length m"] == pytest.approx(res.length_m, abs=1e-4)


def test_outputs_written(rows, tmp_path):
    paths = paper.write_outputs(rows, tmp_path, 2)
    assert {p.name for p in paths} == {"paper-tables.md", "paper-tables.csv", "paper-tables.json"}
    doc = json.loads((tmp_path / "paper-tables.json").read_text())
    assert len(doc["rows"]) == len(rows) and doc["paper"]["table1"][0][1] == "JPS"
    md = (tmp_path / "paper-tables.md").read_text()
    assert "The paper's numbers" in md and "43.36" in md
