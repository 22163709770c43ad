"""``ibjps info``, ``ibjps convert``, ``ibjps maps``: looking at and converting maps."""

from __future__ import annotations

import argparse
import errno
from pathlib import Path

import numpy as np

from ibjps import maps
from ibjps.cli._core import (
    EXIT_OK,
    MAP_HELP,
    _fmt_cell,
    _positive_float,
    _print_json,
    bundled_name,
    command,
    resolve_map,
)
from ibjps.grid.formats import save_map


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


