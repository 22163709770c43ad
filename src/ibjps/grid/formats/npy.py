"""NumPy ``.npy`` arrays: a 2-D bool or integer array, nonzero = blocked, ``array[y, x]`` = cell ``(x, y)``.

Loaded with ``allow_pickle=False``; the header's shape and dtype are checked before the data is read.
Resolution and origin are not stored: pass them as options.
"""

from __future__ import annotations

import io

import numpy as np

from ibjps.errors import MapFormatError
from ibjps.grid.formats import common
from ibjps.grid.gridmap import GridMap


def _read_header(path, fh) -> tuple[tuple[int, ...], np.dtype]:
    try:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, _fortran, dtype = np.lib.format.read_array_header_1_0(fh)
        else:  # 2.0, and 3.0 (utf-8 field names, which plain bool/int arrays do not use)
            shape, _fortran, dtype = np.lib.format.read_array_header_2_0(fh)
    except (ValueError, OSError, SyntaxError, TypeError, EOFError) as exc:
        raise MapFormatError(path, f"not a valid .npy file: {exc}") from None
    return shape, dtype


def load_npy(path, *, resolution: float = 1.0, origin=(0.0, 0.0, 0.0), max_cells: int | None = None,
             name: str | None = None) -> GridMap:
    """Read a 2-D bool/integer ``.npy`` array (nonzero = blocked)."""
    path = common.as_path(path)
    resolution = common.resolution_option(resolution)
    origin = common.origin_option(origin)
    data = common.read_bytes(path)
    if not data:
        raise MapFormatError(path, "empty file (expected a .npy array)")
    fh = io.BytesIO(data)
    shape, dtype = _read_header(path, fh)
    if len(shape) != 2:
        raise MapFormatError(path, f"expected a 2-D array (rows, columns), got shape {shape}")
    if dtype.kind not in "biu":
        raise MapFormatError(path, f"expected a bool or integer array, got dtype {dtype}")
    common.check_size(path, int(shape[1]), int(shape[0]), max_cells)
    fh.seek(0)
    try:
        arr = np.load(fh, allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise MapFormatError(path, f"corrupt or truncated .npy file: {exc}") from None
    return GridMap(arr != 0, resolution=resolution, origin=origin, name=path.stem if name is None else name)


def save_npy(grid: GridMap, path, *, overwrite: bool = False) -> None:
    """Write ``grid.blocked`` as a 2-D bool ``.npy`` array (metric information is not stored)."""
    common.check_grid(grid)
    path = common.as_path(path)
    common.check_writable([path], overwrite)
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(grid.blocked), allow_pickle=False)
    common.write_bytes(path, buf.getvalue(), overwrite)
