"""Choosing a map format by file extension: :func:`load_map`, :func:`save_map`, and the loader registry.

Formats whose reading lives in a higher layer register their loader here with :func:`register_loader`
instead of being imported from here: bags are read by :mod:`ibjps.ros.bag` (the ros layer, needing the
optional ``rosbags`` package), which registers itself when ``ibjps`` is imported, so ``load_map("x.bag")``
works while the grid layer imports nothing above it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from ibjps.errors import MapFormatError
from ibjps.grid.formats import common
from ibjps.grid.formats.ascii import load_ascii, save_ascii
from ibjps.grid.formats.image import load_image, save_image
from ibjps.grid.formats.movingai import load_movingai, save_movingai
from ibjps.grid.formats.npy import load_npy, save_npy
from ibjps.grid.formats.rosmap import load_rosmap, save_rosmap
from ibjps.grid.gridmap import GridMap

__all__ = ["LOADERS", "SAVERS", "load_map", "register_loader", "save_map"]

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


def _load_scen(path, **options) -> GridMap:
    raise MapFormatError(
        path, "this is a scenario file, not a map: use ibjps.load_scenarios(path) for the problems and "
        "ibjps.grid.formats.map_for_scenarios(path) for the map beside it")


#: loaders that take precedence over LOADERS: the registered ones, and .scen (refused with a hint)
_SPECIAL: dict[str, Callable[..., GridMap]] = {".scen": _load_scen}
#: (is_format, loader) for formats stored as a directory (a ROS 2 bag folder)
_DIRECTORY_LOADERS: list[tuple[Callable[[Path], bool], Callable[..., GridMap]]] = []


def register_loader(suffixes: Iterable[str], loader: Callable[..., GridMap], *,
                    directory: Callable[[Path], bool] | None = None) -> None:
    """Let :func:`load_map` read files ending in ``suffixes`` (lower case, with the dot) with ``loader``,
    called as ``loader(path, **options)``; ``directory(path)`` says whether a directory is in the format.
    Registering again replaces the earlier loader."""
    for suffix in suffixes:
        if not suffix.startswith(".") or suffix != suffix.lower():
            raise ValueError(f"a suffix must be lower case and start with a dot, got {suffix!r}")
        _SPECIAL[suffix] = loader
    if directory is not None:
        _DIRECTORY_LOADERS[:] = [(d, f) for d, f in _DIRECTORY_LOADERS if f is not loader]
        _DIRECTORY_LOADERS.append((directory, loader))


def _supported(table) -> str:
    return " ".join(sorted(table))


def load_map(path, **options) -> GridMap:
    """Load a map file, choosing the format by extension. ``options`` go to the format's loader
    (e.g. ``resolution=``, ``origin=``, ``unknown=``, ``threshold=``, ``max_cells=``; ``topic=`` for bags)."""
    path = common.as_path(path)
    ext = path.suffix.lower()
    if ext in _SPECIAL:
        return _SPECIAL[ext](path, **options)
    if path.is_dir():
        for is_format, loader in _DIRECTORY_LOADERS:
            if is_format(path):
                return loader(path, **options)
    loader = LOADERS.get(ext)
    if loader is None:
        raise MapFormatError(path, f"unsupported map file extension {ext or '(none)'!r}; supported: "
                             f"{_supported(LOADERS)}, bags (.bag .db3 .mcap, ROS 2 bag directories) and .scen via "
                             "load_scenarios")
    common.check_exists(path)
    return loader(path, **options)


def save_map(grid: GridMap, path, **options) -> None:
    """Write ``grid`` in the format given by the extension of ``path``. Refuses to replace an existing
    file unless ``overwrite=True``. ``options`` go to the format's writer."""
    path = common.as_path(path)
    ext = path.suffix.lower()
    saver = SAVERS.get(ext)
    if saver is None:
        hint = " (JPEG is lossy; use .png)" if ext in (".jpg", ".jpeg") else ""
        raise ValueError(f"{path}: cannot write maps with extension {ext or '(none)'!r}{hint}; supported: "
                         f"{_supported(SAVERS)}")
    saver(grid, path, **options)
