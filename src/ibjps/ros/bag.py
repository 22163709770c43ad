"""Maps from recorded bags: nav_msgs/OccupancyGrid messages read with the pure-Python ``rosbags`` package.

``load_bag(path, topic="/map")`` reads ROS 1 bags (``.bag``) and ROS 2 bags (a directory with
``metadata.yaml``, or a bare ``.db3`` / ``.mcap`` storage file). No ROS install is needed; ``rosbags`` is
the optional ``ros`` extra (``pip install 'ibjps[ros]'``). This module registers :func:`load_bag` with
``ibjps.load_map`` (the grid layer does not import the ros layer; ``ibjps/__init__`` imports this module).
"""

from __future__ import annotations

from ibjps.errors import MapFormatError
from ibjps.grid.formats import common
from ibjps.grid.formats.dispatch import register_loader
from ibjps.grid.gridmap import GridMap
from ibjps.ros.occupancy import grid_from_msg

__all__ = ["BAG_SUFFIXES", "OCCUPANCY_GRID_TYPES", "is_bag", "load_bag", "occupancy_topics"]

#: File suffixes of bags; a ROS 2 bag may also be a directory holding ``metadata.yaml``.
BAG_SUFFIXES = (".bag", ".db3", ".mcap")
#: The type name of nav_msgs/OccupancyGrid as ROS 1 and ROS 2 (and rosbags) spell it.
OCCUPANCY_GRID_TYPES = ("nav_msgs/msg/OccupancyGrid", "nav_msgs/OccupancyGrid")


def is_bag(path) -> bool:
    """Whether ``path`` looks like a bag (by suffix, or a directory with ``metadata.yaml``)."""
    path = common.as_path(path)
    return path.suffix.lower() in BAG_SUFFIXES or (path.is_dir() and (path / "metadata.yaml").is_file())


def _rosbags(path):
    try:  # lazy: rosbags is the optional ``ros`` extra, needed only to read a bag
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise MapFormatError(path, "reading maps from bags needs the 'rosbags' package: "
                                   "pip install 'ibjps[ros]'") from None
    return AnyReader, Stores, get_typestore


def _open(path):
    AnyReader, Stores, get_typestore = _rosbags(path)
    # ROS 1 bags embed their message definitions; ROS 2 bags may not, so give a typestore to fall back on
    reader = AnyReader([path], default_typestore=get_typestore(Stores.LATEST))
    try:
        reader.open()
    except Exception as exc:  # rosbags raises its own error types (and struct/OSError on corrupt files)
        raise MapFormatError(path, f"cannot read the bag: {type(exc).__name__}: {exc}") from None
    return reader


def _check_path(path):
    if not path.exists():
        raise MapFormatError(path, "file not found")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        raise MapFormatError(path, "is a directory without metadata.yaml, not a ROS 2 bag")


def occupancy_topics(path) -> dict[str, int]:
    """``{topic: message count}`` of the OccupancyGrid topics in the bag at ``path``."""
    path = common.as_path(path)
    _check_path(path)
    reader = _open(path)
    try:
        return {name: info.msgcount for name, info in reader.topics.items() if info.msgtype in OCCUPANCY_GRID_TYPES}
    finally:
        reader.close()


def load_bag(path, *, topic: str | None = None, index: int = -1, unknown: str = "blocked",
             occupied_thresh: float | None = None, free_thresh: float | None = None,
             max_cells: int | None = None, name: str | None = None) -> GridMap:
    """The map in an OccupancyGrid message of the bag at ``path``.

    ``topic``: the topic to read (e.g. ``"/map"``); by default the bag's only OccupancyGrid topic.
    ``index``: which of the topic's messages, in time order (default ``-1``: the last, i.e. the newest map).
    The other options are those of :func:`ibjps.ros.occupancy.grid_from_occupancy` (cell rule, unknown
    cells). Raises :class:`~ibjps.MapFormatError` when ``rosbags`` is not installed, the bag cannot be read,
    the topic is missing or not an OccupancyGrid (listing the OccupancyGrid topics present), the topic has
    no such message, or the message is malformed.
    """
    path = common.as_path(path)
    _check_path(path)
    if isinstance(index, bool) or not isinstance(index, int):
        raise ValueError(f"index must be an integer, got {index!r}")
    reader = _open(path)
    try:
        topics = reader.topics
        grids = sorted(t for t, info in topics.items() if info.msgtype in OCCUPANCY_GRID_TYPES)
        present = ", ".join(grids) if grids else "none"
        if topic is None:
            if len(grids) != 1:
                raise MapFormatError(path, f"the bag has {len(grids)} OccupancyGrid topics ({present}); "
                                           "choose one with topic=")
            topic = grids[0]
        elif topic not in topics:
            raise MapFormatError(path, f"no topic {topic!r} in the bag; OccupancyGrid topics present: {present}")
        elif topic not in grids:
            raise MapFormatError(path, f"topic {topic!r} holds {topics[topic].msgtype}, not "
                                       f"nav_msgs/OccupancyGrid; OccupancyGrid topics present: {present}")
        connections = [c for c in reader.connections if c.topic == topic]
        raw = [(stamp, data, c.msgtype) for c, stamp, data in reader.messages(connections=connections)]
        if not raw:
            raise MapFormatError(path, f"topic {topic!r} has no message")
        try:
            stamp, data, msgtype = raw[index]
        except IndexError:
            raise MapFormatError(path, f"topic {topic!r} has {len(raw)} message(s); index {index} is out of "
                                       "range") from None
        try:
            msg = reader.deserialize(data, msgtype)
        except Exception as exc:
            raise MapFormatError(path, f"cannot decode the message on {topic!r}: {exc}") from None
    finally:
        reader.close()
    try:
        return grid_from_msg(msg, unknown=unknown, occupied_thresh=occupied_thresh, free_thresh=free_thresh,
                             max_cells=max_cells, name=path.stem if name is None else name)
    except ValueError as exc:
        raise MapFormatError(path, f"malformed OccupancyGrid on {topic!r} (message at {stamp} ns): {exc}") from None


def _is_bag_directory(path) -> bool:
    return (path / "metadata.yaml").is_file()


register_loader(BAG_SUFFIXES, load_bag, directory=_is_bag_directory)
