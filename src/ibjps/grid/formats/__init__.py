"""Map file formats: :func:`load_map` / :func:`save_map` dispatch on the (lower-case) file extension.

=====================================  ==========================  =============================
extension                              loader                      writer
=====================================  ==========================  =============================
``.map``                               :func:`load_movingai`       :func:`save_movingai`
``.yaml`` ``.yml``                     :func:`load_rosmap`         :func:`save_rosmap`
``.png .jpg .jpeg .bmp .gif .tif       :func:`load_image`          :func:`save_image` (not JPEG)
.tiff .pgm`` (a bare ``.pgm`` is a
plain image)
``.npy``                               :func:`load_npy`            :func:`save_npy`
``.txt .asc .grid``                    :func:`load_ascii`          :func:`save_ascii`
``.scen``                              use :func:`load_scenarios`
``.bag`` ``.db3`` ``.mcap``, a ROS 2   :func:`ibjps.ros.bag.load_bag`
bag directory                          (the ``ros`` extra)
=====================================  ==========================  =============================

Every malformed input raises :class:`ibjps.errors.MapFormatError` naming the file (and line where it
makes sense). Writers never replace an existing file unless ``overwrite=True``. See ``docs/formats.md``.
"""

from __future__ import annotations

from ibjps.errors import MapFormatError
from ibjps.grid.formats import _common
from ibjps.grid.formats.ascii import load_ascii, save_ascii
from ibjps.grid.formats.image import load_image, save_image
from ibjps.grid.formats.movingai import load_movingai, save_movingai
from ibjps.grid.formats.npy import load_npy, save_npy
from ibjps.grid.formats.rosmap import load_rosmap, save_rosmap
from ibjps.grid.formats.scenarios import (
    Scenario,
    ScenarioSet,
    load_scenarios,
    map_for_scenarios,
    validate_scenarios,
)
from ibjps.grid.gridmap import GridMap

__all__ = [
    "LOADERS",
    "SAVERS",
    "Scenario",
    "ScenarioSet",
    "load_ascii",
    "load_image",
    "load_map",
    "load_movingai",
    "load_npy",
    "load_rosmap",
    "load_scenarios",
    "map_for_scenarios",
    "save_ascii",
    "save_image",
    "save_map",
    "save_movingai",
    "save_npy",
    "save_rosmap",
    "validate_scenarios",
]

_IMAGE_EXTS = (".png", ".jpg", ".jpeg", ".bmp", ".gif", ".tif", ".tiff", ".pgm")

LOADERS = {
    ".map": load_movingai,
    ".yaml": load_rosmap,
    ".yml": load_rosmap,
    **{ext: load_image for ext in _IMAGE_EXTS},
    ".npy": load_npy,
    ".txt": load_ascii,
    ".asc": load_ascii,
    ".grid": load_ascii,
}

SAVERS = {
    ".map": save_movingai,
    ".yaml": save_rosmap,
    ".yml": save_rosmap,
    **{ext: save_image for ext in _IMAGE_EXTS if ext not in (".jpg", ".jpeg")},
    ".npy": save_npy,
    ".txt": save_ascii,
    ".asc": save_ascii,
    ".grid": save_ascii,
}


def _load_bag(path, **options) -> GridMap:
    """An OccupancyGrid from a ROS 1 or ROS 2 bag (``topic=``, ``index=``, ...; see :mod:`ibjps.ros.bag`)."""
    from ibjps.ros.bag import load_bag  # lazy: the ros layer sits above grid, and needs the 'ros' extra

    return load_bag(path, **options)


def _load_scen(path, **options) -> GridMap:
    raise MapFormatError(
        path, "this is a scenario file, not a map: use ibjps.load_scenarios(path) for the problems and "
        "ibjps.grid.formats.map_for_scenarios(path) for the map beside it")


_SPECIAL = {".bag": _load_bag, ".db3": _load_bag, ".mcap": _load_bag, ".scen": _load_scen}


def _supported(table) -> str:
    return " ".join(sorted(table))


def load_map(path, **options) -> GridMap:
    """Load a map file, choosing the format by extension. ``options`` go to the format's loader
    (e.g. ``resolution=``, ``origin=``, ``unknown=``, ``threshold=``, ``max_cells=``; ``topic=`` for bags)."""
    path = _common.as_path(path)
    ext = path.suffix.lower()
    if ext in _SPECIAL:
        return _SPECIAL[ext](path, **options)
    if path.is_dir() and (path / "metadata.yaml").is_file():  # a ROS 2 bag directory
        return _load_bag(path, **options)
    loader = LOADERS.get(ext)
    if loader is None:
        raise MapFormatError(path, f"unsupported map file extension {ext or '(none)'!r}; supported: "
                             f"{_supported(LOADERS)}, bags (.bag .db3 .mcap, ROS 2 bag directories) and .scen via "
                             "load_scenarios")
    _common.check_exists(path)
    return loader(path, **options)


def save_map(grid: GridMap, path, **options) -> None:
    """Write ``grid`` in the format given by the extension of ``path``. Refuses to replace an existing
    file unless ``overwrite=True``. ``options`` go to the format's writer."""
    path = _common.as_path(path)
    ext = path.suffix.lower()
    saver = SAVERS.get(ext)
    if saver is None:
        hint = " (JPEG is lossy; use .png)" if ext in (".jpg", ".jpeg") else ""
        raise ValueError(f"{path}: cannot write maps with extension {ext or '(none)'!r}{hint}; supported: "
                         f"{_supported(SAVERS)}")
    saver(grid, path, **options)
