"""Helpers shared by the format modules: reading files, option checks, the cell limit, safe writing."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ibjps.errors import MapFormatError
from ibjps.grid import gridmap


def as_path(path) -> Path:
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"a map path must be a str or os.PathLike, got {type(path).__name__}")
    return Path(path)


def check_exists(path: Path) -> None:
    """Raise :class:`MapFormatError` (not a bare ``FileNotFoundError``) for a missing or odd input path."""
    if not path.exists():
        raise MapFormatError(path, "file not found")
    if path.is_dir():
        raise MapFormatError(path, "is a directory, not a map file")


def read_bytes(path: Path) -> bytes:
    check_exists(path)
    try:
        return path.read_bytes()
    except OSError as exc:
        raise MapFormatError(path, f"cannot read file: {exc.strerror or exc}") from None


def read_text(path: Path, what: str) -> str:
    """The file as text, or :class:`MapFormatError` for empty, binary or non-UTF-8 content."""
    data = read_bytes(path)
    if not data.strip():
        raise MapFormatError(path, f"empty file (expected {what})")
    if b"\x00" in data:
        raise MapFormatError(path, f"binary data (NUL bytes), not {what}")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise MapFormatError(path, f"not a text file (invalid UTF-8 at byte {exc.start}), expected {what}",
                             line=line) from None
    if text.startswith("\ufeff"):
        text = text[1:]
    return text


def split_lines(text: str) -> list[str]:
    """Lines without their ``\\n`` / ``\\r\\n`` ending; trailing blank lines dropped."""
    lines = text.split("\n")
    lines = [ln[:-1] if ln.endswith("\r") else ln for ln in lines]
    while lines and not lines[-1].strip():
        lines.pop()
    return lines


def max_cells_option(max_cells) -> int:
    if max_cells is None:
        return gridmap.MAX_CELLS
    if isinstance(max_cells, bool) or not isinstance(max_cells, int | np.integer) or max_cells < 1:
        raise ValueError(f"max_cells must be a positive integer, got {max_cells!r}")
    return int(max_cells)


def check_size(path: Path, width: int, height: int, max_cells, line: int | None = None) -> None:
    """Refuse absurd dimensions before anything of that size is allocated."""
    limit = max_cells_option(max_cells)
    if width < 1 or height < 1:
        raise MapFormatError(path, f"map size {width}x{height} is empty", line=line)
    if width * height > limit:
        raise MapFormatError(
            path,
            f"map of {width}x{height} = {width * height} cells exceeds the limit of {limit} cells "
            "(pass max_cells= to raise it)",
            line=line,
        )


def resolution_option(resolution) -> float:
    try:
        res = float(resolution)
    except (TypeError, ValueError):
        raise ValueError(f"resolution must be a number of metres per cell, got {resolution!r}") from None
    if isinstance(resolution, bool) or not math.isfinite(res) or res <= 0:
        raise ValueError(f"resolution must be a positive number of metres per cell, got {resolution!r}")
    return res


def origin_option(origin) -> tuple[float, float, float]:
    try:
        values = tuple(float(v) for v in origin)
    except (TypeError, ValueError):
        raise ValueError(f"origin must be (x, y) or (x, y, yaw) numbers, got {origin!r}") from None
    if len(values) == 2:
        values = (*values, 0.0)
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"origin must be (x, y) or (x, y, yaw) finite numbers, got {origin!r}")
    return values


def unknown_option(unknown, allow_none: bool = False) -> str | None:
    if unknown is None and allow_none:
        return None
    if unknown not in ("blocked", "free"):
        allowed = "'blocked', 'free' or None" if allow_none else "'blocked' or 'free'"
        raise ValueError(f"unknown= must be {allowed}, got {unknown!r}")
    return unknown


def check_grid(grid) -> None:
    if not isinstance(grid, gridmap.GridMap):
        raise TypeError(f"expected a GridMap, got {type(grid).__name__}")


def check_writable(paths, overwrite: bool) -> None:
    """Refuse to replace existing files unless ``overwrite`` is true (checked for all files first)."""
    if overwrite:
        return
    for p in paths:
        if os.path.lexists(p):
            raise FileExistsError(f"{p}: file exists; pass overwrite=True to replace it")


def write_bytes(path: Path, data: bytes, overwrite: bool) -> None:
    # "x" mode makes the no-overwrite rule hold even if the file appears after the check
    mode = "wb" if overwrite else "xb"
    try:
        with open(path, mode) as fh:
            fh.write(data)
    except FileExistsError:
        raise FileExistsError(f"{path}: file exists; pass overwrite=True to replace it") from None


def write_text(path: Path, text: str, overwrite: bool) -> None:
    write_bytes(path, text.encode("utf-8"), overwrite)
