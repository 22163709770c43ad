"""The ``ibjps`` command line: a thin layer over the library.

Adding a subcommand: write a function that adds its arguments to an ``argparse`` parser and a function
that runs it, and register the pair with :func:`command`::

    def _plan_args(p):
        p.add_argument("map", help=MAP_HELP)

    @command("plan", help="plan a path on a map", args=_plan_args)
    def cmd_plan(args) -> int:
        grid = resolve_map(args.map)
        ...
        return 0

Commands appear in ``ibjps --help`` in the order they are registered. A run function returns the exit code
(``None`` means 0). User errors are raised as exceptions (``ValueError`` and its subclasses
:class:`~ibjps.MapFormatError` / :class:`~ibjps.CellError`, ``OSError`` such as a missing file or
``FileExistsError``); :func:`main` turns them into one ``ibjps: error: ...`` line on stderr and exit code 2
(see :func:`user_error_message`, the one place that decides what is a user error).
"""

from __future__ import annotations

import argparse
import errno
import json
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ibjps import maps
from ibjps._version import __version__
from ibjps.errors import CellError, MapFormatError
from ibjps.grid.formats import load_map, save_map

PROG = "ibjps"
EXIT_OK = 0
EXIT_USER_ERROR = 2

MAP_HELP = "a map file (.map, .yaml, .png, .npy, .txt, ...) or the name of a bundled map (see 'ibjps maps')"


# --------------------------------------------------------------------------- command table
@dataclass(frozen=True)
class Command:
    name: str
    help: str
    args: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int | None]
    description: str | None = None


#: name -> :class:`Command`, in registration order (= order in ``ibjps --help``)
COMMANDS: dict[str, Command] = {}


def command(name: str, *, help: str, args: Callable[[argparse.ArgumentParser], None] | None = None,
            description: str | None = None):
    """Decorator registering ``run(args) -> int | None`` as subcommand ``name``."""

    def register(run):
        if name in COMMANDS:
            raise RuntimeError(f"ibjps subcommand {name!r} registered twice")
        COMMANDS[name] = Command(name, help, args or (lambda parser: None), run, description)
        return run

    return register


# --------------------------------------------------------------------------- errors
class UsageError(Exception):
    """Bad command-line syntax (raised instead of argparse's exit so that :func:`main` reports it)."""

    def __init__(self, message: str, prog: str):
        super().__init__(message)
        self.prog = prog


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse would print the usage block and exit; we want one line
        raise UsageError(message, self.prog)


def user_error_message(exc: BaseException) -> str | None:
    """The one-line message for a user error, or ``None`` if ``exc`` is not one (a bug: traceback)."""
    if isinstance(exc, UsageError):
        message = f"{exc} (see '{exc.prog} --help')"
    elif isinstance(exc, (MapFormatError, CellError)):
        message = str(exc)
    elif isinstance(exc, OSError):
        # FileNotFoundError, FileExistsError, IsADirectoryError, PermissionError, ...
        what = exc.strerror or str(exc)
        message = f"{exc.filename}: {what}" if exc.filename is not None else what
    elif isinstance(exc, ValueError):
        message = str(exc)
    else:
        return None
    return " ".join(message.split()) or type(exc).__name__


# --------------------------------------------------------------------------- shared helpers
def bundled_name(spec: str) -> str | None:
    """``spec`` if it names a bundled map, else ``None``."""
    return spec if spec in maps.names() else None


def resolve_map(spec: str, **options):
    """A :class:`~ibjps.GridMap` from a bundled map name or a file path (``options`` go to
    :func:`ibjps.load_map`). Raises ``ValueError`` / ``FileNotFoundError`` with a helpful message."""
    if bundled_name(spec):
        return maps.bundled(spec)
    path = Path(spec)
    if not path.exists():
        if not path.suffix and os.sep not in spec and (os.altsep is None or os.altsep not in spec):
            raise ValueError(f"{spec!r} is neither a file nor a bundled map (bundled maps: "
                             f"{', '.join(maps.names())})")
        raise FileNotFoundError(errno.ENOENT, "no such file", spec)
    return load_map(path, **options)


def _fmt_cell(cell) -> str:
    return f"({cell[0]}, {cell[1]})"


def _print_json(doc) -> None:
    print(json.dumps(doc, indent=2))


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not np.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


# --------------------------------------------------------------------------- info
def map_info(grid, source: str | None = None) -> dict:
    """The facts ``ibjps info`` prints, as a JSON-ready dict."""
    labels, n = grid.connected_components()
    sizes = np.bincount(labels.ravel())[1:] if n else np.zeros(0, dtype=np.int64)
    free_cells = int(grid.free.sum())
    doc = {
        "name": grid.name,
        "source": source,
        "width": grid.width,
        "height": grid.height,
        "cells": grid.n_cells,
        "resolution": grid.resolution,
        "free_share": round(grid.free_share, 6),
        "free_cells": free_cells,
        "blocked_cells": grid.n_cells - free_cells,
        "unknown_cells": 0 if grid.unknown is None else int(grid.unknown.sum()),
        "components": n,
        "largest_component": int(sizes.max()) if n else 0,
        "bounds_m": [float(v) for v in grid.bounds_m()],
        "origin": [float(v) for v in grid.origin],
        "default_query": None,
    }
    return doc


def _info_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("map", help=MAP_HELP)
    p.add_argument("--json", action="store_true", help="print machine-readable JSON instead of text")


@command("info", help="size, resolution, free share, components and extent of a map", args=_info_args)
def cmd_info(args) -> int:
    grid = resolve_map(args.map)
    name = bundled_name(args.map)
    doc = map_info(grid, source=f"bundled:{name}" if name else str(Path(args.map)))
    if name:
        start, goal = maps.default_query(name)
        doc["default_query"] = {"start": list(start), "goal": list(goal)}
    if args.json:
        _print_json(doc)
        return EXIT_OK
    xmin, ymin, xmax, ymax = doc["bounds_m"]
    ox, oy, yaw = doc["origin"]
    rows = [
        ("map", f"{grid.name or '-'} ({doc['source']})"),
        ("size", f"{grid.width} x {grid.height} cells (W x H, {grid.n_cells} cells)"),
        ("resolution", f"{grid.resolution:g} m/cell"),
        ("free", f"{100 * grid.free_share:.1f} % ({doc['free_cells']} cells)"
                 + (f", {doc['unknown_cells']} unknown" if doc["unknown_cells"] else "")),
        ("components", f"{doc['components']} (largest {doc['largest_component']} cells)"),
        ("bounds", f"x {xmin:g} .. {xmax:g} m, y {ymin:g} .. {ymax:g} m"),
        ("origin", f"({ox:g}, {oy:g}, {yaw:g})  [x m, y m, yaw rad]"),
    ]
    if doc["default_query"]:
        q = doc["default_query"]
        rows.append(("query", f"start {_fmt_cell(q['start'])} -> goal {_fmt_cell(q['goal'])}"))
    for key, value in rows:
        print(f"{key + ':':<12} {value}")
    return EXIT_OK


# --------------------------------------------------------------------------- convert
def _convert_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", metavar="IN", help=MAP_HELP)
    p.add_argument("output", metavar="OUT", help="the file to write; its extension picks the format")
    p.add_argument("--resolution", type=_positive_float, metavar="R",
                   help="set the resolution of the written map (metres per cell)")
    p.add_argument("--overwrite", action="store_true", help="replace OUT if it exists")


@command("convert", help="convert a map between formats (by file extension)", args=_convert_args)
def cmd_convert(args) -> int:
    out = Path(args.output)
    if out.exists() and not args.overwrite:
        raise FileExistsError(errno.EEXIST, "already exists (pass --overwrite to replace it)", str(out))
    grid = resolve_map(args.input)
    if args.resolution is not None:
        grid = grid.replace(resolution=args.resolution)
    save_map(grid, out, overwrite=args.overwrite)
    print(f"wrote {out} ({grid.width} x {grid.height} cells, {grid.resolution:g} m/cell)")
    return EXIT_OK


# --------------------------------------------------------------------------- maps
def _maps_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print machine-readable JSON instead of a table")


@command("maps", help="list the bundled maps", args=_maps_args)
def cmd_maps(args) -> int:
    entries = [maps.describe(name) for name in maps.names()]
    if args.json:
        _print_json([{**e, "start": list(e["start"]), "goal": list(e["goal"])} for e in entries])
        return EXIT_OK
    table = [("name", "size", "start", "goal", "description")]
    table += [(e["name"], f"{e['width']}x{e['height']}", _fmt_cell(e["start"]), _fmt_cell(e["goal"]),
               e["description"]) for e in entries]
    widths = [max(len(row[i]) for row in table) for i in range(4)]
    for row in table:
        print("  ".join(cell.ljust(w) for cell, w in zip(row[:4], widths, strict=True)) + "  " + row[4])
    return EXIT_OK


# --------------------------------------------------------------------------- demo
def run_demo(out_dir: str | os.PathLike, repeats: int = 10) -> list[Path]:
    """Write the demo into ``out_dir`` (created if needed) and return the paths written.

    Per bundled map a PNG of the map with its default start and goal; then the paper's reproduction
    (:mod:`ibjps.experiments.paper`): Tables 1-3 printed and written as Markdown/CSV/JSON, and Figs. 8-11
    and 13. Extend this function for more (DWA runs)."""
    from ibjps.viz import save_map_png

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in maps.names():
        grid = maps.bundled(name)
        start, goal = maps.default_query(name)
        info = maps.describe(name)
        title = f"{name}: {grid.width}x{grid.height} complex environment ({info['paper_figure']})"
        written.append(save_map_png(grid, out_dir / f"{name}.png", start=start, goal=goal, title=title))
    return written + run_paper_outputs(out_dir, maps.names(), repeats)


def run_paper_outputs(out_dir, map_names, repeats: int) -> list[Path]:
    """Run the paper's tables on ``map_names``, print them, write tables and figures; returns the paths."""
    from ibjps.experiments import paper

    rows = paper.run_paper(map_names, repeats=repeats)
    print(paper.markdown(rows, repeats))
    return paper.write_outputs(rows, out_dir, repeats) + paper.write_figures(out_dir, map_names)


def _demo_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="ibjps-demo", metavar="DIR",
                   help="directory for the figures (default: ./ibjps-demo)")


@command("demo", help="the paper's tables and figures on the bundled maps (the main job)", args=_demo_args)
def cmd_demo(args) -> int:
    paths = run_demo(args.out)
    print(f"wrote {len(paths)} files to {Path(args.out).resolve()}:")
    for p in paths:
        print(f"  {p}")
    return EXIT_OK


def _paper_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="ibjps-paper", metavar="DIR", help="output directory (default: ./ibjps-paper)")
    p.add_argument("--maps", default=",".join(maps.names()),
                   help="comma-separated bundled maps (default: %(default)s)")
    p.add_argument("--repeats", type=int, default=20,
                   help="timed runs per row after a warm-up; the median is reported (default: %(default)s)")


@command("paper", help="reproduce the paper's Tables 1-3 and Figs. 8-11, 13 on the bundled maps",
         args=_paper_args)
def cmd_paper(args) -> int:
    names = [n.strip() for n in args.maps.split(",") if n.strip()]
    for n in names:
        maps.bundled(n)  # a clear error for an unknown name before any work
    if args.repeats < 1:
        raise ValueError("--repeats must be at least 1")
    paths = run_paper_outputs(args.out, names, args.repeats)
    print(f"wrote {len(paths)} files to {Path(args.out).resolve()}")
    return EXIT_OK


# --------------------------------------------------------------------------- plan
EXIT_NOT_FOUND = 1

_PLAN_DESCRIPTION = """\
Plan a path on MAP from --start to --goal and print the paper's metrics: found,
length in cells and metres, nodes expanded/generated, jump points, turning
points, search time, and whether the configuration guarantees the optimal
8-connected length.

Cells are X,Y = column,row with row 0 at the top (the MovingAI convention).
With --world, X,Y are world coordinates in metres (the map's origin and
resolution, as in a ROS map .yaml); negative values work as --start -1.5,2 or
--start=-1.5,2. On a bundled map an omitted --start or --goal is taken from the
map's default query (see 'ibjps maps').

Exit codes:
  0  a path was found
  1  the goal is unreachable from the start: a result, not an error (the
     metrics are still printed, with found=false / "found": false)
  2  a user error: bad option, unreadable map, start or goal off the map or
     inside an obstacle (one line on stderr)"""


def _parse_point(text: str) -> tuple[float, float]:
    """``"X,Y"`` -> two finite numbers (checked to be cells or converted from metres later)."""
    parts = text.replace(";", ",").split(",")
    if len(parts) != 2 or not all(p.strip() for p in parts):
        raise argparse.ArgumentTypeError(f"expected X,Y (two numbers separated by a comma), got {text!r}")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y (two numbers separated by a comma), got {text!r}") from None
    if not (np.isfinite(x) and np.isfinite(y)):
        raise argparse.ArgumentTypeError(f"coordinates must be finite numbers, got {text!r}")
    return x, y


def _plan_args(p: argparse.ArgumentParser) -> None:
    from ibjps.search.heuristics import HEURISTICS, WEIGHTS
    from ibjps.search.presets import MEET_RULES, algorithm_names

    # let "-1.5,2" be a value (negative world coordinates are the rule on ROS maps), not an unknown option
    if hasattr(p, "_negative_number_matcher"):
        import re

        p._negative_number_matcher = re.compile(r"^-\d+$|^-\d*\.\d+$|^-?(\d+\.?\d*|\.\d+)[,;]-?(\d+\.?\d*|\.\d+)$")
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.add_argument("map", help=MAP_HELP)
    p.add_argument("--start", type=_parse_point, metavar="X,Y",
                   help="start cell (or world point with --world); default: the bundled map's query")
    p.add_argument("--goal", type=_parse_point, metavar="X,Y",
                   help="goal cell (or world point with --world); default: the bundled map's query")
    p.add_argument("--world", action="store_true",
                   help="read --start/--goal as world coordinates in metres (map origin and resolution)")
    p.add_argument("--algorithm", "-a", default="ibjps", metavar="NAME",
                   help=f"planner (default: ibjps); one of: {', '.join(algorithm_names())}")
    p.add_argument("--heuristic", metavar="NAME",
                   help=f"override the preset's heuristic: {', '.join(HEURISTICS)}")
    p.add_argument("--weight", metavar="W",
                   help=f"override the preset's heuristic weight: a number >= 0 or {' / '.join(WEIGHTS)}")
    p.add_argument("--prune", action=argparse.BooleanOptionalAction, default=None,
                   help="line-of-sight pruning of the waypoints (default: as the preset)")
    p.add_argument("--corner-cutting", action=argparse.BooleanOptionalAction, default=None,
                   help="allow diagonal moves past one blocked corner cell (default: no)")
    p.add_argument("--meet", choices=MEET_RULES, default=None,
                   help="bidirectional stopping rule: optimal (default) or first (the paper's first overlap)")
    p.add_argument("--json", action="store_true", help="print the result as JSON (the PlanResult fields)")
    p.add_argument("--plot", metavar="PNG", help="also draw the map, searched cells and path into this PNG")


def _query_point(grid, value, what: str, world: bool) -> tuple[int, int]:
    """A checked cell from a parsed ``--start``/``--goal`` value (``CellError`` naming the problem)."""
    x, y = value
    if world:
        cell = grid.world_to_cell(x, y)
        try:
            return grid.check_cell(cell, what)
        except CellError as exc:
            raise CellError(f"{what} at ({x:g}, {y:g}) m: {exc}") from None
    if x != int(x) or y != int(y):
        raise ValueError(f"--{what} {x:g},{y:g}: cell coordinates must be integers (pass --world for metres)")
    return grid.check_cell((int(x), int(y)), what)


def plan_query(args) -> tuple[object, tuple[int, int], tuple[int, int]]:
    """The map and checked start/goal cells of a ``plan`` command line."""
    grid = resolve_map(args.map)
    name = bundled_name(args.map)
    default = maps.default_query(name) if name else None
    cells = []
    for what, value, fallback in (("start", args.start, default and default[0]),
                                  ("goal", args.goal, default and default[1])):
        if value is None:
            if fallback is None:
                raise ValueError(f"--{what} X,Y is required for a map file (only bundled maps have a default "
                                 f"query)")
            cells.append(grid.check_cell(fallback, what))
        else:
            cells.append(_query_point(grid, value, what, args.world))
    return grid, cells[0], cells[1]


def _json_safe(value):
    """``value`` with non-finite floats as ``None`` (JSON has no Infinity/NaN)."""
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _print_plan_table(grid, source: str, res) -> None:
    opts = res.options
    flags = [f"heuristic {opts.get('heuristic')}", f"weight {opts.get('weight')}"]
    if opts.get("bidirectional"):
        flags.append(f"meet {opts.get('meet')}")
    flags.append("pruned" if opts.get("prune") else "not pruned")
    flags.append("corner cutting" if opts.get("corner_cutting") else "no corner cutting")
    if res.found:
        length = f"{res.length:.4f} cells ({res.length_m:.4f} m at {grid.resolution:g} m/cell)"
        if opts.get("prune") and res.raw_length != res.length:
            length += f"; {res.raw_length:.4f} cells before pruning"
    else:
        length = "- (no path)"
    ws, wg = grid.cell_to_world(*res.start), grid.cell_to_world(*res.goal)
    rows = [
        ("map", f"{grid.name or '-'} ({source}, {grid.width} x {grid.height} cells)"),
        ("start", f"{_fmt_cell(res.start)}  [{ws[0]:g}, {ws[1]:g} m]"),
        ("goal", f"{_fmt_cell(res.goal)}  [{wg[0]:g}, {wg[1]:g} m]"),
        ("algorithm", f"{res.algorithm} ({opts.get('policy')}, "
                      f"{'bidirectional' if opts.get('bidirectional') else 'one direction'}; {', '.join(flags)})"),
        ("found", "yes" if res.found else "no: the goal is unreachable from the start"),
        ("length", length),
        ("waypoints", str(len(res.waypoints))),
        ("expanded", f"{res.nodes_expanded} nodes"),
        ("generated", f"{res.nodes_generated} nodes"),
        ("jump points", f"{res.jump_points} (distinct cells put on an open list)"),
        ("turning pts", str(res.turning_points)),
        ("search time", f"{1e3 * res.search_time_s:.3f} ms"),
        ("optimal", "guaranteed (optimal 8-connected length)" if res.guaranteed_optimal
                    else "not guaranteed by this configuration"),
    ]
    for key, value in rows:
        print(f"{key + ':':<13} {value}")


@command("plan", help="plan a path on a map and print its metrics", args=_plan_args,
         description=_PLAN_DESCRIPTION)
def cmd_plan(args) -> int:
    from ibjps.planner import plan

    grid, start, goal = plan_query(args)
    options = dict(heuristic=args.heuristic, weight=args.weight, prune=args.prune,
                   corner_cutting=args.corner_cutting, meet=args.meet)
    res = plan(grid, start, goal, args.algorithm, **options)
    name = bundled_name(args.map)
    source = f"bundled:{name}" if name else str(Path(args.map))
    written = None
    if args.plot:
        from ibjps.viz.paths import save_plan_png

        written = save_plan_png(grid, res, args.plot)
    if args.json:
        doc = {"map": source, **res.to_dict()}
        if written is not None:
            doc["plot"] = str(written)
        print(json.dumps(_json_safe(doc), indent=2, allow_nan=False))
    else:
        _print_plan_table(grid, source, res)
        if written is not None:
            print(f"{'plot:':<13} wrote {written}")
    return EXIT_OK if res.found else EXIT_NOT_FOUND


# --------------------------------------------------------------------------- entry point
def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="I-BJPS path planning on occupancy grids.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    parser.add_argument("--traceback", action="store_true",
                        help="show the Python traceback of an error (for debugging)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for cmd in COMMANDS.values():
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.description or cmd.help)
        cmd.args(p)
        p.set_defaults(_run=cmd.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the ``ibjps`` command line; returns the exit code (0 ok, 1 no path found by ``plan``, 2 user
    error)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = None
    try:
        args = parser.parse_args(argv)
        code = args._run(args)
        return EXIT_OK if code is None else int(code)
    except SystemExit as exc:  # --help / --version
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `ibjps maps | head -1`
        try:
            sys.stdout = open(os.devnull, "w")  # silence the flush at interpreter exit
        except OSError:
            pass
        return EXIT_OK
    except Exception as exc:
        message = user_error_message(exc)
        if message is None or (args is not None and args.traceback) or "--traceback" in argv:
            raise
        print(f"{PROG}: error: {message}", file=sys.stderr)
        return EXIT_USER_ERROR


if __name__ == "__main__":
    raise SystemExit(main())
