"""ibjps simulate: the paper30 run, a random one on a map file, the suite, and its errors."""

import json

import numpy as np

from clihelp import assert_user_error, run


def _err(capsys, argv, fragment):
    code, _, err = run(capsys, *argv)
    assert_user_error(code, err, fragment)


def test_simulate_paper30_writes_the_figure_and_reports(tmp_path, capsys):
    code, out, _ = run(capsys, "simulate", "--out", tmp_path, "--json")
    doc = json.loads(out)
    assert code == 0 and doc["outcome"] == "reached" and doc["scenario"] == "paper30"
    assert (tmp_path / "paper30.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "paper30.json").read_text())["outcome"] == "reached"


def test_simulate_a_random_scenario_on_a_map_file_with_a_gif(tmp_path, capsys):
    f = tmp_path / "room.npy"
    b = np.zeros((16, 16), bool)
    b[4:12, 8] = True
    np.save(f, b)
    gif = tmp_path / "run.gif"
    code, out, _ = run(capsys, "simulate", f, "--seed", "3", "--out", tmp_path, "--gif", gif)
    assert code in (0, 1) and "outcome:" in out
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    # an existing GIF is not overwritten without --overwrite
    _err(capsys, ["simulate", f, "--out", tmp_path, "--gif", gif], "already exists")


def test_simulate_errors_are_one_line(tmp_path, capsys):
    p = tmp_path / "p.yaml"
    p.write_text("max_speed: 2\n")
    _err(capsys, ["simulate", "--params", p, "--out", tmp_path], "unknown parameter(s) max_speed")
    _err(capsys, ["simulate", "--scenario", "nope", "--out", tmp_path], "unknown scenario")
    _err(capsys, ["simulate", "complex30", "--scenario", "paper30", "--out", tmp_path], "own map")
    _err(capsys, ["simulate", "--suite", "0", "--out", tmp_path], "at least 1")
    _err(capsys, ["simulate", "--oracle", "--out", tmp_path], "only applies to --suite")


def test_print_params_lists_every_default(capsys):
    code, out, _ = run(capsys, "simulate", "--print-params")
    assert code == 0 and "path_weight: 0.6" in out and "max_vel_x: 1.5" in out


def test_suite_compares_with_the_baseline(tmp_path, capsys):
    code, out, _ = run(capsys, "simulate", "--suite", "1", "--seed", "22", "--out", tmp_path)
    assert code == 0 and "| success_rate |" in out and "baseline" in out
    doc = json.loads((tmp_path / "suite-1-seed22.json").read_text())
    assert {r["controller"] for r in doc["runs"]} == {"ibjps", "baseline"}
    assert doc["summary"]["ibjps"]["runs"] == 1


def test_map_errors_name_the_file(tmp_path, capsys):
    _err(capsys, ["simulate", tmp_path / "missing.map", "--out", tmp_path], "missing.map")


def test_static_only_suite_drops_the_moving_obstacles(tmp_path, capsys):
    code, out, _ = run(capsys, "simulate", "--suite", "1", "--seed", "22", "--static-only", "--out", tmp_path)
    doc = json.loads((tmp_path / "suite-1-seed22-static.json").read_text())
    assert code == 0 and all(r["moving"] == 0 for r in doc["runs"])
    assert all(r["collision_with"] != "moving" for r in doc["runs"])


def test_the_oracle_column_says_which_scenarios_could_be_solved(tmp_path, capsys):
    code, out, _ = run(capsys, "simulate", "--suite", "1", "--seed", "22", "--oracle", "--out", tmp_path)
    doc = json.loads((tmp_path / "suite-1-seed22.json").read_text())
    assert code == 0 and "| solvable_by_oracle |" in out
    assert all(r["solvable"] is True for r in doc["runs"])  # both rows: an omniscient robot gets there
    s = doc["summary"]["ibjps"]
    assert s["solvable_by_oracle"] == 1 and s["success_rate_of_solvable"] == s["success_rate"]
    assert "--oracle" in (tmp_path / "suite-1-seed22.md").read_text()


def test_family_scenarios_and_their_errors(tmp_path, capsys, monkeypatch):
    _err(capsys, ["simulate", "--suite", "1", "--family", "nope", "--out", tmp_path], "unknown scenario family")
    _err(capsys, ["simulate", "complex30", "--scenario", "crowd-3", "--out", tmp_path], "own map")
    # --irsim hands the namespace to the integration, imported only then
    import sys
    import types

    seen = {}
    fake = types.ModuleType("ibjps.integrations.irsim")
    fake.main_simulate = lambda args: seen.setdefault("world", args.irsim) and 0
    monkeypatch.setitem(sys.modules, "ibjps.integrations.irsim", fake)
    code, _, _ = run(capsys, "simulate", "--irsim", "w.yaml", "--out", tmp_path)
    assert code == 0 and seen["world"] == "w.yaml"
