"""``ibjps plan``: one query, its metrics, optionally a plot."""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import numpy as np

from ibjps import maps
from ibjps.cli._core import (
    EXIT_OK,
    MAP_HELP,
    _fmt_cell,
    bundled_name,
    command,
    resolve_map,
)
from ibjps.errors import CellError
from ibjps.planner import plan
from ibjps.search.heuristics import HEURISTICS, WEIGHTS
from ibjps.search.presets import MEET_RULES, algorithm_names
from ibjps.viz.paths import save_plan_png  # (imports matplotlib on first draw only)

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
    # let "-1.5,2" be a value (negative world coordinates are the rule on ROS maps), not an unknown option
    if hasattr(p, "_negative_number_matcher"):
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
    grid, start, goal = plan_query(args)
    options = dict(heuristic=args.heuristic, weight=args.weight, prune=args.prune,
                   corner_cutting=args.corner_cutting, meet=args.meet)
    res = plan(grid, start, goal, args.algorithm, **options)
    name = bundled_name(args.map)
    source = f"bundled:{name}" if name else str(Path(args.map))
    written = None
    if args.plot:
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


