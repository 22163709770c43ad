"""The ibjps command line (ibjps.cli), run in-process through main() and once as `python -m ibjps`."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

import ibjps
from clihelp import assert_user_error, run
from ibjps import cli, maps
from ibjps.cli._core import Command


def test_version(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0
    assert out.strip() == f"ibjps {ibjps.__version__}"


#: every subcommand in the order of ``ibjps --help`` (the import order in ibjps/cli/__init__.py): a
#: registration module dropped from that list, or a command renamed, shows here
COMMANDS = ["info", "convert", "maps", "demo", "paper", "plan", "simulate", "bench", "ros", "params"]


def test_every_command_registered_in_help_order(capsys):
    assert list(cli.COMMANDS) == COMMANDS
    code, out, _ = run(capsys, "--help")
    assert code == 0 and out.startswith("usage: ibjps")
    listed = [line.split()[0] for line in out.splitlines() if re.match(r"^    \S", line)]
    assert listed == COMMANDS


@pytest.mark.parametrize("name", COMMANDS)
def test_help_of_each_command_is_its_own(capsys, name):
    code, out, _ = run(capsys, name, "--help")
    assert code == 0
    assert out.startswith(f"usage: ibjps {name}")
    cmd = cli.COMMANDS[name]
    assert " ".join((cmd.description or cmd.help).split()) in " ".join(out.split())


def test_main_runs_the_command_and_reports_only_user_errors(capsys, monkeypatch):
    """main() returns the command's exit code (None = 0), turns a user error into one line and exit 2, and
    lets a bug (or any error under --traceback) through with its traceback."""
    def probe(args):
        if args.what == "value":
            raise ValueError("bad\nvalue")
        if args.what == "bug":
            raise RuntimeError("a bug")
        return None if args.what == "none" else 7

    monkeypatch.setitem(cli.COMMANDS, "probe",
                        Command("probe", "probe", lambda p: p.add_argument("what"), probe))
    assert run(capsys, "probe", "none")[0] == 0
    assert run(capsys, "probe", "seven")[0] == 7
    code, _, err = run(capsys, "probe", "value")
    assert_user_error(code, err, "bad value")
    with pytest.raises(RuntimeError, match="a bug"):
        cli.main(["probe", "bug"])
    with pytest.raises(ValueError, match="bad"):
        cli.main(["--traceback", "probe", "value"])
    code, _, err = run(capsys, "probe")  # a missing argument is a usage error naming the subcommand
    assert_user_error(code, err, "ibjps probe --help")


def test_a_name_cannot_be_registered_twice():
    with pytest.raises(RuntimeError, match="twice"):
        cli.command("info", help="again")(lambda args: 0)
    assert cli.COMMANDS["info"].help != "again"


def test_no_command_is_a_usage_error(capsys):
    code, _, err = run(capsys)
    assert_user_error(code, err)


def test_maps_lists_bundled(capsys):
    code, out, _ = run(capsys, "maps")
    assert code == 0
    for name in maps.names():
        start, goal = maps.default_query(name)
        line = next(line for line in out.splitlines() if line.startswith(name))
        assert f"({start[0]}, {start[1]})" in line and f"({goal[0]}, {goal[1]})" in line
    code, out, _ = run(capsys, "maps", "--json")
    assert [m["name"] for m in json.loads(out)] == maps.names()


def test_info_bundled_text(capsys):
    code, out, _ = run(capsys, "info", "complex30")
    assert code == 0
    assert "30 x 30 cells" in out
    assert "1 m/cell" in out
    assert "components:  1" in out


def test_info_bundled_json(capsys):
    code, out, _ = run(capsys, "info", "complex30", "--json")
    assert code == 0
    doc = json.loads(out)
    grid = maps.bundled("complex30")
    assert (doc["width"], doc["height"]) == (30, 30)
    assert doc["resolution"] == 1.0
    assert doc["free_share"] == pytest.approx(grid.free_share, abs=1e-6)
    assert doc["components"] == 1 and doc["largest_component"] == doc["free_cells"]
    assert doc["bounds_m"] == [0.0, 0.0, 30.0, 30.0]
    assert doc["origin"] == [0.0, 0.0, 0.0]
    start, goal = maps.default_query("complex30")
    assert doc["default_query"] == {"start": list(start), "goal": list(goal)}


def test_demo_writes_maps_tables_and_figures(capsys, tmp_path):
    out_dir = tmp_path / "demo"
    code, out, _ = run(capsys, "demo", "--out", str(out_dir))
    assert code == 0
    names = maps.names()
    for n in names:
        assert (out_dir / f"{n}.png").stat().st_size > 1000
    figs = sorted(p.name for p in out_dir.glob("fig*.png"))
    # Figs. 8-10, Figs. 11 and 13 on the 30x30 and 50x50 maps, and Fig. 12 (the DWA run)
    assert len(figs) == len(names) + 2 * 2 + 1 and "fig12_dwa.png" in figs
    assert (out_dir / "fig12_dwa.gif").read_bytes()[:6] == b"GIF89a"
    assert "Fig. 12 (DWA, paper30): reached" in out
    for p in out_dir.glob("*.png"):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 1000
        assert p.name in out
    assert "Table 1" in out and "Table 3" in out
    assert (out_dir / "paper-tables.md").read_text().count("| complex30 |") >= 5


def test_missing_file(capsys, tmp_path):
    missing = tmp_path / "nope.map"
    code, _, err = run(capsys, "info", str(missing))
    assert_user_error(code, err, "nope.map")


def test_unknown_bundled_name(capsys):
    code, _, err = run(capsys, "info", "complex31")
    assert_user_error(code, err, "complex31", "complex30")


def test_bad_option(capsys):
    code, _, err = run(capsys, "info", "complex30", "--no-such-option")
    assert_user_error(code, err, "--no-such-option")


def test_bad_resolution(capsys, tmp_path):
    code, _, err = run(capsys, "convert", "complex30", str(tmp_path / "x.map"), "--resolution", "-1")
    assert_user_error(code, err, "--resolution")


def test_convert_refuses_overwrite(capsys, tmp_path):
    out = tmp_path / "out.map"
    out.write_text("keep me")
    code, _, err = run(capsys, "convert", "complex30", str(out))
    assert_user_error(code, err, "--overwrite")
    assert out.read_text() == "keep me"


def test_error_mapping_is_one_line():
    err = ibjps.MapFormatError("m.map", "bad\nheader", line=3)
    assert cli.user_error_message(err) == "m.map:3: bad header"
    assert cli.user_error_message(FileNotFoundError(2, "no such file", "x.map")) == "x.map: no such file"
    assert cli.user_error_message(ibjps.CellError("start (1, 2) is inside an obstacle"))
    assert cli.user_error_message(RuntimeError("a bug")) is None


# ----------------------------------------------------------------- these need ibjps.load_map / save_map
def test_bad_extension(capsys, tmp_path):
    bad = tmp_path / "map.xyz"
    bad.write_text("whatever")
    code, _, err = run(capsys, "info", str(bad))
    assert_user_error(code, err)


def test_bad_output_extension(capsys, tmp_path):
    code, _, err = run(capsys, "convert", "complex30", str(tmp_path / "out.xyz"))
    assert_user_error(code, err)


def test_malformed_map_file(capsys, tmp_path):
    bad = tmp_path / "broken.map"
    bad.write_text("type octile\nheight 3\nwidth 3\nmap\n...\n")
    code, _, err = run(capsys, "info", str(bad))
    assert_user_error(code, err, "broken.map")


def test_convert_roundtrip_and_info(capsys, tmp_path):
    out = tmp_path / "c30.map"
    code, _, err = run(capsys, "convert", "complex30", str(out), "--resolution", "0.05")
    assert code == 0, err
    code, text, _ = run(capsys, "info", str(out), "--json")
    assert code == 0
    doc = json.loads(text)
    assert (doc["width"], doc["height"]) == (30, 30)
    assert doc["free_cells"] == int(maps.bundled("complex30").free.sum())
    code, _, err = run(capsys, "convert", str(out), str(out), "--overwrite")
    assert code == 0, err


# ----------------------------------------------------------------- as a separate process
def test_python_m_ibjps():
    proc = subprocess.run([sys.executable, "-m", "ibjps", "--version"], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0
    assert proc.stdout.strip() == f"ibjps {ibjps.__version__}"
    proc = subprocess.run([sys.executable, "-m", "ibjps", "info", "no-such-map"], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("ibjps: error: ")


# ----------------------------------------------------------------- the map figure behind `demo`
def test_draw_map_orientation_and_markers():
    from ibjps.viz import draw_map

    grid = maps.bundled("complex30")
    start, goal = maps.default_query("complex30")
    ax = draw_map(grid, start=start, goal=goal, title="t")
    assert ax.get_ylim() == (29.5, -0.5)  # row 0 at the top
    assert ax.get_xlim() == (-0.5, 29.5)
    (image,) = ax.get_images()
    assert image.get_array().shape == (30, 30)
    markers = {line.get_marker(): line.get_xydata().tolist() for line in ax.get_lines()}
    assert markers == {"o": [list(start)], "*": [list(goal)]}
    assert ax.get_title() == "t"
    if "matplotlib.pyplot" in sys.modules:  # nothing was opened through pyplot
        assert not sys.modules["matplotlib.pyplot"].get_fignums()
