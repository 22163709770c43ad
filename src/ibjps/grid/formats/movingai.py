"""MovingAI benchmark ``.map`` files (https://movingai.com/benchmarks/formats.html).

::

    type octile
    height H
    width W
    map
    <H rows of W characters>

Passable: ``.`` ``G`` ``S``; blocked: ``@`` ``O`` ``T`` ``W``. Any other character is an error. The
``type``/``height``/``width`` lines may come in any order before ``map``. CRLF line endings and trailing
blank lines are accepted. The format stores no metric information: ``resolution`` and ``origin`` are options.
"""

from __future__ import annotations

import numpy as np

from ibjps.errors import MapFormatError
from ibjps.grid.formats import common
from ibjps.grid.gridmap import GridMap

PASSABLE = ".GS"
BLOCKED = "@OTW"

# byte -> 0 free, 1 blocked, 2 not a MovingAI terrain character
_LUT = np.full(256, 2, dtype=np.uint8)
for _c in PASSABLE:
    _LUT[ord(_c)] = 0
for _c in BLOCKED:
    _LUT[ord(_c)] = 1


def _parse_header(path, lines) -> tuple[int, int, int]:
    """``(height, width, index of the first map row)``."""
    seen: dict[str, int] = {}
    for i, raw in enumerate(lines):
        line_no = i + 1
        words = raw.split()
        if not words:
            raise MapFormatError(path, "blank line in the header", line=line_no)
        key = words[0].lower()
        if key == "map" and len(words) == 1:
            for needed in ("height", "width"):
                if needed not in seen:
                    raise MapFormatError(path, f"header has no '{needed}' line before 'map'", line=line_no)
            return seen["height"], seen["width"], i + 1
        if key not in ("type", "height", "width") or len(words) != 2:
            raise MapFormatError(
                path, f"bad header line {raw.strip()[:40]!r} (expected 'type octile', 'height H', "
                "'width W' and then 'map')", line=line_no)
        if key in seen:
            raise MapFormatError(path, f"duplicate '{key}' line in the header", line=line_no)
        if key == "type":
            if words[1] != "octile":
                raise MapFormatError(path, f"unsupported map type {words[1][:20]!r} (expected 'octile')",
                                     line=line_no)
            seen[key] = 0
            continue
        try:
            value = int(words[1])
        except ValueError:
            raise MapFormatError(path, f"{key} must be an integer, got {words[1][:20]!r}",
                                 line=line_no) from None
        if value < 1:
            raise MapFormatError(path, f"{key} must be positive, got {value}", line=line_no)
        seen[key] = value
    raise MapFormatError(path, "no 'map' line: the header never ends", line=len(lines) or None)


def load_movingai(path, *, resolution: float = 1.0, origin=(0.0, 0.0, 0.0), max_cells: int | None = None,
                  name: str | None = None) -> GridMap:
    """Read a MovingAI ``.map`` file into a :class:`GridMap`."""
    path = common.as_path(path)
    resolution = common.resolution_option(resolution)
    origin = common.origin_option(origin)
    text = common.read_text(path, "a MovingAI .map file")
    lines = common.split_lines(text)
    height, width, first = _parse_header(path, lines)
    common.check_size(path, width, height, max_cells, line=first)
    rows = lines[first:]
    if len(rows) < height:
        raise MapFormatError(
            path, f"truncated map: header says height {height} but only {len(rows)} rows follow",
            line=len(lines) + 1)
    if len(rows) > height:
        raise MapFormatError(
            path, f"more rows than the header's height {height} (row {height + 1} of the map is here)",
            line=first + height + 1)
    for i, row in enumerate(rows):
        if len(row) != width:
            raise MapFormatError(path, f"row {i} has {len(row)} characters, the header says width {width}",
                                 line=first + i + 1)
    try:
        data = "".join(rows).encode("ascii")
    except UnicodeEncodeError as exc:
        i, col = divmod(exc.start, width)
        raise MapFormatError(path, f"unknown map character {rows[i][col]!r} at column {col + 1}",
                             line=first + i + 1) from None
    codes = _LUT[np.frombuffer(data, dtype=np.uint8)].reshape(height, width)
    bad = np.argwhere(codes == 2)
    if bad.size:
        i, col = (int(v) for v in bad[0])
        raise MapFormatError(
            path, f"unknown map character {rows[i][col]!r} at column {col + 1} (MovingAI terrain is "
            f"{PASSABLE} passable, {BLOCKED} blocked)", line=first + i + 1)
    return GridMap(codes == 1, resolution=resolution, origin=origin,
                   name=path.stem if name is None else name)


def save_movingai(grid: GridMap, path, *, overwrite: bool = False) -> None:
    """Write ``grid`` as a MovingAI ``.map`` (``.`` free, ``@`` blocked; LF line endings).

    Resolution, origin and the unknown mask are not stored by this format."""
    common.check_grid(grid)
    path = common.as_path(path)
    common.check_writable([path], overwrite)
    chars = np.where(grid.blocked, ord("@"), ord(".")).astype(np.uint8)
    body = b"\n".join(row.tobytes() for row in chars)
    header = f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n".encode("ascii")
    common.write_bytes(path, header + body + b"\n", overwrite)
