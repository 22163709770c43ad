"""ROS ``map_server`` maps: a YAML file plus a PGM/PNG image.

YAML keys (as map_server): ``image`` (relative to the YAML file), ``resolution`` (m/cell), ``origin``
``[x, y, yaw]`` (pose of the lower-left corner), ``negate`` (0/1), ``occupied_thresh``, ``free_thresh``,
``mode`` (``trinary``/``scale``/``raw``). ``image`` and ``resolution`` are required; the others default
to ``[0, 0, 0]``, 0, 0.65, 0.196 and ``trinary``. Other keys are ignored, as map_server does.

Pixel semantics follow map_server: the pixel's channels are averaged (in ``trinary`` mode an alpha channel
is averaged in too, in ``scale``/``raw`` it is left out; paletted images use their colours), ``negate``
turns the average ``a`` into ``255 - a``, then ``p = (255 - a) / 255``; ``p > occupied_thresh`` is
occupied, ``p < free_thresh`` free, anything else unknown. Our grid is boolean, so ``scale`` mode reads like
``trinary`` (the in-between values are unknown). In ``raw`` mode ``a`` (truncated to an integer) is the
occupancy in percent: ``a/100 >= occupied_thresh`` occupied, ``a/100 < free_thresh`` free, the rest --
including 101..255, e.g. 255 = -1 -- unknown.

Image row 0 is the top of the map, which is also our row 0, so rows are copied straight across;
:meth:`GridMap.cell_to_world` does the flip to world y-up.
"""

from __future__ import annotations

import io
import json
import math
import re
from pathlib import Path

import numpy as np
import yaml
from PIL import Image

from ibjps.errors import MapFormatError
from ibjps.grid.formats import common
from ibjps.grid.formats.image import read_image
from ibjps.grid.gridmap import GridMap

MODES = ("trinary", "scale", "raw")
DEFAULTS = {"origin": (0.0, 0.0, 0.0), "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196,
            "mode": "trinary"}
#: Pixel values written by :func:`save_rosmap` (as map_saver writes them).
OCCUPIED_VALUE, FREE_VALUE, UNKNOWN_VALUE = 0, 254, 205


class _Doc:
    """The YAML mapping plus the line of each key's value, for error messages."""

    def __init__(self, path: Path, text: str):
        self.path = path
        try:
            data = yaml.safe_load(text)
            node = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            problem = getattr(exc, "problem", None) or str(exc)
            context = getattr(exc, "context", None)
            msg = f"invalid YAML: {problem}" + (f" ({context})" if context else "")
            raise MapFormatError(path, msg, line=None if mark is None else mark.line + 1) from None
        if not isinstance(data, dict):
            raise MapFormatError(path, "expected a YAML mapping of map_server keys (image, resolution, "
                                 f"origin, ...), got {type(data).__name__}", line=1)
        self.data = data
        self.lines: dict[str, int] = {}
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode):
                    self.lines[key.value] = value.start_mark.line + 1

    def error(self, key: str, message: str) -> MapFormatError:
        return MapFormatError(self.path, message, line=self.lines.get(key))

    def number(self, key: str, value=None) -> float:
        value = self.data.get(key, DEFAULTS.get(key)) if value is None else value
        # PyYAML reads e.g. ``1e-05`` (no dot) as a string; map_server's yaml-cpp reads it as a number
        if isinstance(value, bool) or not isinstance(value, int | float | str):
            raise self.error(key, f"{key} must be a number, got {value!r}")
        try:
            out = float(value)
        except ValueError:
            raise self.error(key, f"{key} must be a number, got {value!r}") from None
        if not math.isfinite(out):
            raise self.error(key, f"{key} must be a finite number, got {value!r}")
        return out


def load_rosmap(path, *, unknown: str = "blocked", max_cells: int | None = None,
                name: str | None = None) -> GridMap:
    """Read a map_server YAML map. ``unknown="blocked"`` (default) or ``"free"`` decides what unknown
    cells become; they are kept in ``GridMap.unknown`` either way."""
    path = common.as_path(path)
    unknown = common.unknown_option(unknown)
    doc = _Doc(path, common.read_text(path, "a ROS map_server YAML file"))
    data = doc.data
    for key in ("image", "resolution"):
        if key not in data:
            raise MapFormatError(path, f"missing required key '{key}'", line=None)

    image = data["image"]
    if not isinstance(image, str) or not image.strip():
        raise doc.error("image", f"image must be a file name, got {image!r}")
    resolution = doc.number("resolution")
    if resolution <= 0:
        raise doc.error("resolution", f"resolution must be positive (metres per cell), got {resolution!r}")

    origin = data.get("origin", DEFAULTS["origin"])
    if not isinstance(origin, list | tuple) or len(origin) not in (2, 3):
        raise doc.error("origin", f"origin must be a list [x, y, yaw], got {origin!r}")
    origin = tuple(doc.number("origin", v) for v in origin)

    negate = data.get("negate", DEFAULTS["negate"])
    if negate not in (0, 1) or isinstance(negate, float):
        raise doc.error("negate", f"negate must be 0 or 1, got {negate!r}")
    occ_th = doc.number("occupied_thresh")
    free_th = doc.number("free_thresh")
    for key, value in (("occupied_thresh", occ_th), ("free_thresh", free_th)):
        if not 0 <= value <= 1:
            raise doc.error(key, f"{key} must be in [0, 1], got {value!r}")
    if free_th >= occ_th:
        raise doc.error("free_thresh",
                        f"free_thresh ({free_th!r}) must be below occupied_thresh ({occ_th!r})")
    mode = data.get("mode", DEFAULTS["mode"])
    if mode not in MODES:
        raise doc.error("mode", f"mode must be one of {', '.join(MODES)}, got {mode!r}")

    image_path = Path(image).expanduser()
    if not image_path.is_absolute():
        image_path = path.parent / image_path
    if not image_path.is_file():
        raise doc.error("image", f"image file {image!r} not found (looked for {image_path})")

    pixels, has_alpha = read_image(image_path, max_cells, _channels, what="a map image")
    occupied, free = classify(pixels, has_alpha, negate=bool(negate), occupied_thresh=occ_th,
                              free_thresh=free_th, mode=mode)
    unknown_mask = ~(occupied | free)
    blocked = occupied | (unknown_mask if unknown == "blocked" else False)
    return GridMap(blocked, resolution=resolution, origin=origin, name=path.stem if name is None else name,
                   unknown=unknown_mask)


def _channels(img) -> tuple[np.ndarray, bool]:
    """``(H, W, C)`` uint8 pixels and whether the last channel is alpha."""
    mode = img.mode
    if mode == "1":
        img = img.convert("L")
    elif mode in ("LA", "La", "PA", "RGBa"):
        img = img.convert("RGBA")
    elif mode == "P":
        img = img.convert("RGBA" if "transparency" in img.info else "RGB")
    elif mode not in ("L", "RGB", "RGBA"):
        img = img.convert("RGB")
    arr = np.asarray(img, dtype=np.uint8)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    return arr, img.mode == "RGBA"


def classify(pixels: np.ndarray, has_alpha: bool, *, negate: bool, occupied_thresh: float, free_thresh: float,
             mode: str) -> tuple[np.ndarray, np.ndarray]:
    """map_server's per-pixel rule: ``(occupied, free)`` bool masks; cells in neither are unknown."""
    pixels = np.asarray(pixels, dtype=np.float64)
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if has_alpha and mode != "trinary":
        pixels = pixels[:, :, :-1]
    avg = pixels.sum(axis=2) / pixels.shape[2]
    if negate:
        avg = 255.0 - avg
    if mode == "raw":
        percent = np.floor(avg) / 100.0
        in_range = percent <= 1.0
        return in_range & (percent >= occupied_thresh), in_range & (percent < free_thresh)
    occ = (255.0 - avg) / 255.0
    return occ > occupied_thresh, occ < free_thresh


def _yaml_float(value: float) -> str:
    """``repr`` of a float, spelled so that PyYAML reads it back as the same float (it wants a '.')."""
    text = repr(float(value))
    mantissa, e, exponent = text.partition("e")
    if e and "." not in mantissa:
        text = f"{mantissa}.0e{exponent}"
    return text


def _yaml_str(value: str) -> str:
    if re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*", value) and yaml.safe_load(value) == value:
        return value
    return json.dumps(value, ensure_ascii=False)  # a JSON string is a valid YAML double-quoted scalar


def save_rosmap(grid: GridMap, yaml_path, *, image_format: str = "pgm", overwrite: bool = False) -> None:
    """Write ``grid`` as map_server YAML + image beside it (``<stem>.pgm`` or ``.png``), trinary mode:
    occupied 0, free 254, unknown (``grid.unknown``) 205, negate 0, thresholds 0.65 / 0.196."""
    common.check_grid(grid)
    yaml_path = common.as_path(yaml_path)
    fmt = str(image_format).lower()
    if fmt not in ("pgm", "png"):
        raise ValueError(f"image_format must be 'pgm' or 'png', got {image_format!r}")
    image_path = yaml_path.with_suffix("." + fmt)
    if image_path == yaml_path:
        raise ValueError(f"{yaml_path}: the YAML file needs a .yaml or .yml extension")
    common.check_writable([yaml_path, image_path], overwrite)

    pixels = np.where(grid.blocked, OCCUPIED_VALUE, FREE_VALUE).astype(np.uint8)
    if grid.unknown is not None:
        pixels[grid.unknown] = UNKNOWN_VALUE
    if fmt == "pgm":
        data = f"P5\n{grid.width} {grid.height}\n255\n".encode("ascii") + pixels.tobytes()
    else:
        buf = io.BytesIO()
        Image.fromarray(pixels).save(buf, format="PNG")
        data = buf.getvalue()
    ox, oy, yaw = grid.origin
    text = (
        f"image: {_yaml_str(image_path.name)}\n"
        "mode: trinary\n"
        f"resolution: {_yaml_float(grid.resolution)}\n"
        f"origin: [{_yaml_float(ox)}, {_yaml_float(oy)}, {_yaml_float(yaw)}]\n"
        "negate: 0\n"
        f"occupied_thresh: {DEFAULTS['occupied_thresh']!r}\n"
        f"free_thresh: {DEFAULTS['free_thresh']!r}\n"
    )
    common.write_bytes(image_path, data, overwrite)
    common.write_text(yaml_path, text, overwrite)
