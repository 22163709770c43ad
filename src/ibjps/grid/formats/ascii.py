"""Plain text grids (``.txt``, ``.asc``, ``.grid``): one line per row, row 0 at the top.

``#``, ``@`` and ``1`` are blocked; ``.`` and ``0`` are free. All rows must have the same width. Trailing
spaces/tabs on a row, CRLF endings and trailing blank lines are ignored; any other character (including a
space inside a row) is an error naming the line and column. No header and no metric information:
``resolution`` and ``origin`` are options.
"""

from __future__ import annotations

import numpy as np

from ibjps.errors import MapFormatError
from ibjps.grid.formats import common
from ibjps.grid.gridmap import GridMap

BLOCKED_CHARS = "#@1"
FREE_CHARS = ".0"


def load_ascii(path, *, resolution: float = 1.0, origin=(0.0, 0.0, 0.0), max_cells: int | None = None,
               name: str | None = None) -> GridMap:
    """Read a text grid into a :class:`GridMap`."""
    path = common.as_path(path)
    resolution = common.resolution_option(resolution)
    origin = common.origin_option(origin)
    text = common.read_text(path, "a text grid")
    rows = [row.rstrip(" \t") for row in common.split_lines(text)]
    width = len(rows[0])
    if width == 0:
        raise MapFormatError(path, "first row is empty", line=1)
    # check the size before building anything of that size (a huge file is read, but not expanded)
    common.check_size(path, width, len(rows), max_cells)
    lut = {c: True for c in BLOCKED_CHARS} | {c: False for c in FREE_CHARS}
    allowed = set(lut)
    for i, row in enumerate(rows):
        if len(row) != width:
            raise MapFormatError(path, f"row has {len(row)} characters, the first row has {width}",
                                 line=i + 1)
        if not allowed.issuperset(row):
            col = next(j for j, c in enumerate(row) if c not in allowed)
            raise MapFormatError(
                path, f"unknown character {row[col]!r} at column {col + 1} (use {BLOCKED_CHARS} for blocked, "
                f"{FREE_CHARS} for free)", line=i + 1)
    blocked = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(len(rows), width)
    blocked = np.isin(blocked, np.frombuffer(BLOCKED_CHARS.encode("ascii"), dtype=np.uint8))
    return GridMap(blocked, resolution=resolution, origin=origin, name=path.stem if name is None else name)


def save_ascii(grid: GridMap, path, *, blocked_char: str = "#", free_char: str = ".",
               overwrite: bool = False) -> None:
    """Write ``grid`` as a text grid (``#`` blocked, ``.`` free by default; LF line endings)."""
    common.check_grid(grid)
    path = common.as_path(path)
    if blocked_char not in BLOCKED_CHARS or free_char not in FREE_CHARS or len(blocked_char) != 1 \
            or len(free_char) != 1:
        raise ValueError(f"blocked_char must be one of {BLOCKED_CHARS!r} and free_char one of {FREE_CHARS!r}")
    common.check_writable([path], overwrite)
    chars = np.where(grid.blocked, ord(blocked_char), ord(free_char)).astype(np.uint8)
    common.write_bytes(path, b"\n".join(row.tobytes() for row in chars) + b"\n", overwrite)
