"""Plain images as occupancy grids (PNG, JPEG, BMP, GIF, TIFF, bare PGM) via Pillow.

Dark pixels are obstacles: a pixel whose luminance (Pillow's ``"L"`` conversion, ITU-R 601-2) is below
``threshold * 255`` is blocked. Alpha is ignored; multi-frame files (GIF, TIFF) use their first frame. Image
row 0 is the top map row. The format stores no metric information: ``resolution`` and ``origin`` are options.
"""

from __future__ import annotations

import io
import math
import warnings

import numpy as np
from PIL import Image, UnidentifiedImageError

from ibjps.errors import MapFormatError
from ibjps.grid.formats import common
from ibjps.grid.gridmap import GridMap

#: The grey level written for unknown cells (as ROS map_server's map_saver does).
UNKNOWN_GREY = 205

_SAVE_FORMATS = {".png": "PNG", ".bmp": "BMP", ".gif": "GIF", ".tif": "TIFF", ".tiff": "TIFF", ".pgm": "PPM"}
_DECODE_ERRORS = (UnidentifiedImageError, OSError, SyntaxError, ValueError, EOFError, IndexError, TypeError)
_HIGH_DEPTH = ("I", "F")


def read_image(path, max_cells, convert, what: str = "an image"):
    """Open ``path``, check its size against the cell limit from the header alone, then decode the first
    frame and return ``convert(image)``. Every failure is a :class:`MapFormatError` naming ``path``."""
    path = common.as_path(path)
    common.check_exists(path)
    if path.stat().st_size == 0:
        raise MapFormatError(path, f"empty file (expected {what})")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            img = Image.open(path)
    except Image.DecompressionBombError as exc:
        # Pillow's own guard fires above ~179 M pixels, beyond our cell limit anyway
        limit = common.max_cells_option(max_cells)
        raise MapFormatError(path, f"image exceeds the limit of {limit} cells ({exc})") from None
    except _DECODE_ERRORS as exc:
        raise MapFormatError(path, f"cannot read as {what}: {exc}") from None
    with img:
        width, height = img.size
        common.check_size(path, width, height, max_cells)
        if img.mode.split(";")[0] in _HIGH_DEPTH:
            raise MapFormatError(path, f"unsupported image mode {img.mode!r} (16-bit or float pixels); "
                                 "save the map as an 8-bit greyscale or RGB image")
        try:
            img.load()
            return convert(img)
        except _DECODE_ERRORS as exc:
            raise MapFormatError(path, f"corrupt or truncated image: {exc}") from None


def _luminance(img: Image.Image) -> np.ndarray:
    if img.mode != "L":
        img = img.convert("L")
    return np.asarray(img, dtype=np.uint8)


def load_image(path, *, threshold: float = 0.5, resolution: float = 1.0, origin=(0.0, 0.0, 0.0),
               unknown: str | None = None, max_cells: int | None = None, name: str | None = None) -> GridMap:
    """Read a plain image: luminance ``< threshold * 255`` is blocked.

    ``unknown=None`` (default) uses the threshold only. ``unknown="blocked"`` or ``"free"`` first marks pixels
    of exactly grey 205 (what :func:`save_image` writes with ``mark_unknown=True``) as unknown, keeps them in
    ``GridMap.unknown`` and makes them blocked or free.
    """
    path = common.as_path(path)
    threshold = _threshold_option(threshold)
    resolution = common.resolution_option(resolution)
    origin = common.origin_option(origin)
    unknown = common.unknown_option(unknown, allow_none=True)
    lum = read_image(path, max_cells, _luminance)
    blocked = lum < threshold * 255
    mask = None
    if unknown is not None:
        mask = lum == UNKNOWN_GREY
        blocked = np.where(mask, unknown == "blocked", blocked)
    return GridMap(blocked, resolution=resolution, origin=origin, name=path.stem if name is None else name,
                   unknown=mask)


def _threshold_option(threshold) -> float:
    try:
        value = float(threshold)
    except (TypeError, ValueError):
        raise ValueError(f"threshold must be a number in [0, 1], got {threshold!r}") from None
    if isinstance(threshold, bool) or not math.isfinite(value) or not 0 <= value <= 1:
        raise ValueError(f"threshold must be a number in [0, 1] (share of full brightness), "
                         f"got {threshold!r}")
    return value


def save_image(grid: GridMap, path, *, mark_unknown: bool = False, overwrite: bool = False) -> None:
    """Write ``grid`` as an 8-bit greyscale image: blocked black (0), free white (255).

    The format comes from the extension (``.png .bmp .gif .tif .tiff .pgm``; JPEG is refused because it is
    lossy). With ``mark_unknown`` the cells of ``grid.unknown`` are written grey 205 (read them back with
    ``load_image(..., unknown=...)``); by default they are written as what they are, blocked or free.
    """
    common.check_grid(grid)
    path = common.as_path(path)
    ext = path.suffix.lower()
    if ext in (".jpg", ".jpeg"):
        raise ValueError(f"{path}: JPEG is lossy and would not give back the same map; write PNG instead")
    if ext not in _SAVE_FORMATS:
        raise ValueError(f"{path}: cannot write images with extension {ext!r} "
                         f"(supported: {' '.join(sorted(_SAVE_FORMATS))})")
    common.check_writable([path], overwrite)
    pixels = np.where(grid.blocked, 0, 255).astype(np.uint8)
    if mark_unknown and grid.unknown is not None:
        pixels[grid.unknown] = UNKNOWN_GREY
    buf = io.BytesIO()
    Image.fromarray(pixels).save(buf, format=_SAVE_FORMATS[ext])
    common.write_bytes(path, buf.getvalue(), overwrite)
