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
bag directory                          (the ``ros`` extra;
                                       registered by the ros layer)
=====================================  ==========================  =============================

Every malformed input raises :class:`ibjps.errors.MapFormatError` naming the file (and line where it
makes sense). Writers never replace an existing file unless ``overwrite=True``. See ``docs/formats.md``.
The dispatch and the loader registry are in :mod:`ibjps.grid.formats.dispatch`.
"""

from __future__ import annotations

from ibjps.grid.formats.ascii import load_ascii, save_ascii
from ibjps.grid.formats.dispatch import LOADERS, SAVERS, load_map, register_loader, save_map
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
    "register_loader",
    "save_ascii",
    "save_image",
    "save_map",
    "save_movingai",
    "save_npy",
    "save_rosmap",
    "validate_scenarios",
]
