"""The bundled test maps: the paper's three "complex environment" raster maps (Section 4.1, Figs. 8-10).

>>> from ibjps import maps
>>> maps.names()
['complex30', 'complex50', 'complex80']
>>> grid = maps.bundled("complex30")
>>> start, goal = maps.default_query("complex30")

The maps are shipped as MovingAI ``.map`` files plus ``bundled.json`` in ``ibjps/grid/data`` (regenerate
them with ``ibjps/grid/data/make_bundled.py``). They are read here with a small private reader so that this
module does not depend on :func:`ibjps.load_map`.
"""

from __future__ import annotations

import functools
import json
from importlib import resources

import numpy as np

from ibjps.grid.gridmap import GridMap

_DATA_PACKAGE = "ibjps.grid.data"
_INDEX = "bundled.json"

__all__ = ["bundled", "default_query", "describe", "names"]


@functools.cache
def _index() -> dict[str, dict]:
    text = resources.files(_DATA_PACKAGE).joinpath(_INDEX).read_text(encoding="utf-8")
    return {entry["name"]: entry for entry in json.loads(text)["maps"]}


def _entry(name: str) -> dict:
    index = _index()
    try:
        return index[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown bundled map {name!r}; valid names: {', '.join(index)}") from None


def _parse_map(text: str, source: str) -> np.ndarray:
    """Parse the MovingAI files shipped with ibjps (``.`` free, ``@`` obstacle, nothing else)."""
    lines = text.splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        key, _, value = lines[i].partition(" ")
        header[key] = value.strip()
        i += 1
    height, width = int(header["height"]), int(header["width"])
    rows = lines[i + 1: i + 1 + height]
    if len(rows) != height or any(len(r) != width or set(r) - {".", "@"} for r in rows):
        raise RuntimeError(f"bundled map file {source} is damaged")  # a packaging bug, not user input
    return np.array([[c == "@" for c in r] for r in rows], dtype=bool)


@functools.cache
def _load(name: str) -> GridMap:
    entry = _entry(name)
    text = resources.files(_DATA_PACKAGE).joinpath(entry["file"]).read_text(encoding="utf-8")
    blocked = _parse_map(text, entry["file"])
    return GridMap(blocked, resolution=float(entry["resolution"]), name=name)


def names() -> list[str]:
    """Names of the bundled maps, smallest first."""
    return list(_index())


def bundled(name: str) -> GridMap:
    """The bundled map ``name`` as a :class:`~ibjps.GridMap` (``grid.name == name``). The grid is
    immutable, so the same object is returned on every call."""
    _entry(name)  # unknown or unhashable names -> ValueError before the cache sees them
    return _load(name)


def default_query(name: str) -> tuple[tuple[int, int], tuple[int, int]]:
    """The start and goal cells ``((x, y), (x, y))`` the map was designed for (start bottom-left, goal
    top-right, as in the paper's figures)."""
    entry = _entry(name)
    sx, sy = entry["start"]
    gx, gy = entry["goal"]
    return (int(sx), int(sy)), (int(gx), int(gy))


def describe(name: str) -> dict:
    """Metadata of map ``name``: name, description, width, height, resolution, start, goal,
    paper_figure, file."""
    entry = _entry(name)
    start, goal = default_query(name)
    return {
        "name": name,
        "description": entry["description"],
        "width": int(entry["width"]),
        "height": int(entry["height"]),
        "resolution": float(entry["resolution"]),
        "start": start,
        "goal": goal,
        "paper_figure": entry.get("paper_figure"),
        "file": entry["file"],
    }
