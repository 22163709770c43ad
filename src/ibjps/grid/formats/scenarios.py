"""MovingAI scenario files (``.map.scen``).

First line ``version 1`` (tab separated) or ``version 1.0`` (older, space separated, as in bg512); then one
problem per line::

    bucket  map  map_width  map_height  start_x  start_y  goal_x  goal_y  optimal_length

Fields are split on any whitespace. The ``map`` field may hold an upstream path
(``maps/dao/arena.map``); only its basename matters, and the map used is the ``.map`` file beside the
``.scen`` file (same name without ``.scen``).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from ibjps.errors import MapFormatError
from ibjps.grid.formats import common
from ibjps.grid.formats.dispatch import load_map
from ibjps.grid.gridmap import GridMap

SUPPORTED_VERSIONS = ("1", "1.0")
_FIELDS = ("bucket", "map", "map_width", "map_height", "start_x", "start_y", "goal_x", "goal_y",
           "optimal_length")


@dataclass(frozen=True)
class Scenario:
    """One start/goal problem. ``start``/``goal`` are cells ``(x, y)``; ``line`` is the 1-based line in
    the ``.scen`` file."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    line: int


def _basename(name: str) -> str:
    return name.replace("\\", "/").rsplit("/", 1)[-1]


@dataclass(frozen=True)
class ScenarioSet:
    """The problems of one ``.scen`` file, in file order. Iterable, sized and indexable."""

    path: Path
    version: str
    scenarios: tuple[Scenario, ...]

    def __iter__(self) -> Iterator[Scenario]:
        return iter(self.scenarios)

    def __len__(self) -> int:
        return len(self.scenarios)

    def __getitem__(self, index):
        return self.scenarios[index]

    def map_path(self) -> Path:
        """The ``.map`` file beside the scenario file: the same name without ``.scen``. If that does not
        exist, the basename of the scenarios' ``map`` field in the same folder is tried."""
        path = Path(self.path)
        candidates = []
        if path.suffix.lower() == ".scen":
            candidates.append(path.with_suffix(""))
        if self.scenarios:
            candidates.append(path.parent / _basename(self.scenarios[0].map_name))
        for candidate in candidates:
            if candidate.exists():
                return candidate
        return candidates[0] if candidates else path.with_suffix(".map")


def _parse_int(path, line_no, field, text) -> int:
    try:
        return int(text)
    except ValueError:
        raise MapFormatError(path, f"{field} must be an integer, got {text[:20]!r}", line=line_no) from None


def _parse_line(path, line_no, words) -> Scenario:
    if len(words) < len(_FIELDS):
        raise MapFormatError(
            path, f"too few fields: got {len(words)}, expected {len(_FIELDS)} ({' '.join(_FIELDS)})",
            line=line_no)
    if len(words) > len(_FIELDS):
        raise MapFormatError(path, f"too many fields: got {len(words)}, expected {len(_FIELDS)}",
                             line=line_no)
    bucket = _parse_int(path, line_no, "bucket", words[0])
    width, height, sx, sy, gx, gy = (
        _parse_int(path, line_no, f, w) for f, w in zip(_FIELDS[2:8], words[2:8], strict=True))
    try:
        length = float(words[8])
    except ValueError:
        raise MapFormatError(path, f"optimal_length must be a number, got {words[8][:20]!r}",
                             line=line_no) from None
    if not math.isfinite(length) or length < 0:
        raise MapFormatError(path, f"optimal_length must be a finite number >= 0, got {words[8][:20]!r}",
                             line=line_no)
    if width < 1 or height < 1:
        raise MapFormatError(path, f"map size {width}x{height} is not positive", line=line_no)
    for what, (x, y) in (("start", (sx, sy)), ("goal", (gx, gy))):
        if not (0 <= x < width and 0 <= y < height):
            raise MapFormatError(
                path, f"{what} ({x}, {y}) is outside the {width}x{height} map this line declares",
                line=line_no)
    return Scenario(bucket=bucket, map_name=words[1], width=width, height=height, start=(sx, sy),
                    goal=(gx, gy), optimal_length=length, line=line_no)


def validate_scenarios(scenarios: ScenarioSet, grid: GridMap) -> None:
    """Check every problem against ``grid``: same size, start and goal on the map and free."""
    common.check_grid(grid)
    path = scenarios.path
    for sc in scenarios:
        if (sc.width, sc.height) != (grid.width, grid.height):
            raise MapFormatError(
                path,
                f"scenario is for a {sc.width}x{sc.height} map but the map is {grid.width}x{grid.height}",
                line=sc.line)
        for what, (x, y) in (("start", sc.start), ("goal", sc.goal)):
            if not grid.in_bounds(x, y):
                raise MapFormatError(path, f"{what} ({x}, {y}) is off the {grid.width}x{grid.height} map",
                                     line=sc.line)
            if grid.blocked[y, x]:
                raise MapFormatError(path, f"{what} ({x}, {y}) is a blocked cell of the map", line=sc.line)


def load_scenarios(path, grid: GridMap | None = None, *, validate: bool = False,
                   **map_options) -> ScenarioSet:
    """Read a ``.scen`` file.

    With ``grid`` (or ``validate=True``, which loads the map beside the file with ``map_options``), every
    problem is checked against the map; problems raise :class:`MapFormatError` naming the line.
    """
    path = common.as_path(path)
    text = common.read_text(path, "a MovingAI .scen file")
    lines = common.split_lines(text)
    first = lines[0].split()
    if len(first) != 2 or first[0].lower() != "version":
        raise MapFormatError(path, f"first line must be 'version 1', got {lines[0].strip()[:40]!r}", line=1)
    if first[1] not in SUPPORTED_VERSIONS:
        raise MapFormatError(path, f"unsupported scenario version {first[1][:20]!r} (supported: 1, 1.0)",
                             line=1)
    scenarios = []
    for i, raw in enumerate(lines[1:], start=2):
        words = raw.split()
        if words:
            scenarios.append(_parse_line(path, i, words))
    result = ScenarioSet(path=path, version=first[1], scenarios=tuple(scenarios))
    if grid is None and validate:
        grid = map_for_scenarios(result, **map_options)
    if grid is not None:
        validate_scenarios(result, grid)
    return result


def map_for_scenarios(scenarios, **options) -> GridMap:
    """The :class:`GridMap` a ``.scen`` file (path or :class:`ScenarioSet`) belongs to: the ``.map``
    beside it."""
    if not isinstance(scenarios, ScenarioSet):
        scenarios = load_scenarios(scenarios)
    return load_map(scenarios.map_path(), **options)
