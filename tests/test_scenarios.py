"""MovingAI scenario files: the shared benchmark set, both versions, validation and malformed lines."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

import ibjps
from ibjps import GridMap, MapFormatError
from ibjps.grid.formats import ScenarioSet, load_scenarios, map_for_scenarios

# (scen file, version, number of problem rows, map size (height, width)) from SOURCES.md
SHARED_SCENARIOS = [
    ("dao/arena.map.scen", "1", 160, (49, 49)),
    ("dao/den011d.map.scen", "1", 780, (167, 247)),
    ("da2/ca_cave.map.scen", "1", 600, (277, 183)),
    ("sc1/Aftershock.map.scen", "1", 1810, (512, 512)),
    ("bg512/AR0011SR.map.scen", "1.0", 1280, (512, 512)),
    ("maze/maze512-1-0.map.scen", "1", 11960, (512, 512)),
    ("maze/maze512-32-0.map.scen", "1", 5760, (512, 512)),
    ("random/random512-10-0.map.scen", "1", 1670, (512, 512)),
    ("random/random512-40-0.map.scen", "1", 3060, (512, 512)),
    ("room/8room_000.map.scen", "1", 1940, (512, 512)),
    ("room/32room_000.map.scen", "1", 1900, (512, 512)),
    ("street/Berlin_0_256.map.scen", "1", 930, (256, 256)),
    ("street/Boston_0_512.map.scen", "1", 1890, (512, 512)),
]

MAP = "type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n"


@pytest.mark.parametrize("rel, version, count, shape", SHARED_SCENARIOS, ids=[s[0] for s in SHARED_SCENARIOS])
def test_shared_scenarios(movingai_dir, rel, version, count, shape):
    path = movingai_dir / rel
    grid = map_for_scenarios(path)
    assert grid.shape == shape
    scen = load_scenarios(path, grid=grid)  # validates every start/goal against the map
    assert isinstance(scen, ScenarioSet)
    assert scen.version == version and len(scen) == count
    assert scen.map_path() == path.with_suffix("")
    first = scen[0]
    assert (first.height, first.width) == shape and first.line == 2
    assert all(sc.optimal_length >= 0 for sc in scen)
    assert [sc.line for sc in scen] == list(range(2, count + 2))


def test_arena_first_rows(movingai_dir):
    scen = load_scenarios(movingai_dir / "dao" / "arena.map.scen", validate=True)
    assert scen[0] == ibjps.Scenario(bucket=0, map_name="maps/dao/arena.map", width=49, height=49,
                                     start=(1, 11), goal=(1, 12), optimal_length=1.0, line=2)
    assert scen[1].goal == (1, 10) and scen[1].optimal_length == 2.0


def test_bg512_space_separated(movingai_dir):
    scen = load_scenarios(movingai_dir / "bg512" / "AR0011SR.map.scen")
    assert scen.version == "1.0"
    assert scen[0].map_name == "maps/bgmaps/AR0011SR.map"
    assert scen[0].start == (210, 395) and scen[0].goal == (87, 201) and scen[0].optimal_length == 244.95
    assert scen.map_path().name == "AR0011SR.map"


# ---------------------------------------------------------------------------------- small files
def _files(tmp_path, scen_text, map_text=MAP, name="t"):
    (tmp_path / f"{name}.map").write_text(map_text)
    path = tmp_path / f"{name}.map.scen"
    path.write_text(scen_text)
    return path


def test_parse_both_separators_and_blank_lines(tmp_path):
    path = _files(tmp_path, "version 1\n0\tmaps/x/t.map\t4\t3\t0\t0\t3\t2\t3.82842712\n\n"
                            "1  t.map 4 3  3 0  0 2 3.8284\r\n\n")
    scen = load_scenarios(path, validate=True)
    assert len(scen) == 2 and list(scen)[1].line == 4  # line 3 is blank
    assert scen[0].start == (0, 0) and scen[0].goal == (3, 2)
    assert scen[1].map_name == "t.map"
    with pytest.raises(dataclasses.FrozenInstanceError):
        scen[0].bucket = 5
    with pytest.raises(dataclasses.FrozenInstanceError):
        scen.version = "2"
    assert map_for_scenarios(scen).shape == (3, 4)


def test_map_path_falls_back_to_the_map_field_basename(tmp_path):
    (tmp_path / "arena.map").write_text(MAP)
    path = tmp_path / "problems.txt"
    path.write_text("version 1\n0\tmaps/dao/arena.map\t4\t3\t0\t0\t3\t2\t3.8\n")
    assert load_scenarios(path).map_path() == tmp_path / "arena.map"
    assert map_for_scenarios(path).shape == (3, 4)


def test_validation_with_a_given_grid(tmp_path):
    path = _files(tmp_path, "version 1\n0\tt.map\t4\t3\t0\t0\t3\t2\t3.8\n")
    free = GridMap(np.zeros((3, 4), bool))
    assert len(load_scenarios(path, grid=free)) == 1
    wall = GridMap(np.zeros((3, 4), bool)).replace(blocked=np.eye(3, 4, dtype=bool))
    with pytest.raises(MapFormatError, match=r"start \(0, 0\) is a blocked cell") as info:
        load_scenarios(path, grid=wall)
    assert info.value.line == 2 and info.value.path == str(path)


def test_missing_map_for_validation(tmp_path):
    path = tmp_path / "lonely.map.scen"
    path.write_text("version 1\n0\tlonely.map\t4\t3\t0\t0\t3\t2\t3.8\n")
    with pytest.raises(MapFormatError, match="not found") as info:
        load_scenarios(path, validate=True)
    assert info.value.path == str(tmp_path / "lonely.map")


# ---------------------------------------------------------------------------------- malformed
ROW = "0\tt.map\t4\t3\t0\t0\t3\t2\t3.8"
MALFORMED = [
    ("empty", "", None, "empty"),
    ("no version", ROW + "\n", 1, "version 1"),
    ("bad version", "version 7\n" + ROW + "\n", 1, "unsupported scenario version"),
    ("too few fields", f"version 1\n{ROW}\n0\tt.map\t4\t3\t0\t0\t3\t2\n", 3, "too few fields"),
    ("too many fields", f"version 1\n{ROW}\t9\n", 2, "too many fields"),
    ("non-numeric coordinate", "version 1\n0\tt.map\t4\t3\tzero\t0\t3\t2\t3.8\n", 2, "start_x.*integer"),
    ("non-numeric bucket", "version 1\nb\tt.map\t4\t3\t0\t0\t3\t2\t3.8\n", 2, "bucket.*integer"),
    ("non-numeric length", "version 1\n0\tt.map\t4\t3\t0\t0\t3\t2\tfar\n", 2, "optimal_length.*number"),
    ("nan length", "version 1\n0\tt.map\t4\t3\t0\t0\t3\t2\tnan\n", 2, "finite"),
    ("start outside", "version 1\n0\tt.map\t4\t3\t4\t0\t3\t2\t3.8\n", 2, r"start \(4, 0\) is outside"),
    ("goal negative", "version 1\n0\tt.map\t4\t3\t0\t0\t3\t-1\t3.8\n", 2, r"goal \(3, -1\) is outside"),
    ("width mismatch", f"version 1\n{ROW}\n0\tt.map\t5\t3\t0\t0\t3\t2\t3.8\n", 3,
     "5x3 map but the map is 4x3"),
    ("goal blocked", "version 1\n0\tt.map\t4\t3\t0\t0\t1\t1\t1.4\n", 2, r"goal \(1, 1\) is a blocked cell"),
    ("binary", "version 1\n\x00\x01\x02\n", None, "binary"),
]


@pytest.mark.parametrize("text, line, pattern", [m[1:] for m in MALFORMED], ids=[m[0] for m in MALFORMED])
def test_malformed_scenarios(tmp_path, text, line, pattern):
    path = _files(tmp_path, text)
    with pytest.raises(MapFormatError) as info:
        load_scenarios(path, validate=True)
    err = info.value
    assert err.path == str(path) and str(path) in str(err)
    assert err.line == line, str(err)
    if line is not None:
        assert f"{path}:{line}:" in str(err)
    assert re.search(pattern, str(err)), str(err)


def test_invalid_utf8_scenario(tmp_path):
    path = _files(tmp_path, "")
    path.write_bytes(b"version 1\n0\tt\xe9.map\t4\t3\t0\t0\t3\t2\t3.8\n")
    with pytest.raises(MapFormatError, match="UTF-8") as info:
        load_scenarios(path)
    assert info.value.line == 2


def test_load_map_on_a_scen_points_to_load_scenarios(tmp_path):
    path = _files(tmp_path, f"version 1\n{ROW}\n")
    with pytest.raises(MapFormatError, match="load_scenarios"):
        ibjps.load_map(path)


def test_missing_scen_file(tmp_path):
    with pytest.raises(MapFormatError, match="not found"):
        load_scenarios(tmp_path / "none.map.scen")
