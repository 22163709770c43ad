"""Maps from bags: real ROS 1 and ROS 2 bags written with the rosbags writers and read back through
``ibjps.load_map`` (no ROS install needed)."""

from __future__ import annotations

import builtins

import numpy as np
import pytest
from rosbags.rosbag1 import Writer as Writer1  # rosbags is in the 'test' extra (and the 'ros' one)
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

import ibjps
from ibjps.errors import MapFormatError
from ibjps.ros.bag import load_bag, occupancy_topics
from ibjps.ros.occupancy import occupancy_from_grid, quaternion_from_yaw

STORE1 = get_typestore(Stores.ROS1_NOETIC)
STORE2 = get_typestore(Stores.ROS2_HUMBLE)


def _grid(seed=0, origin=(-2.0, 3.5, 0.25)):
    rng = np.random.default_rng(seed)
    blocked = rng.random((6, 9)) < 0.3
    unknown = np.zeros_like(blocked)
    unknown[0, :2] = True
    return ibjps.GridMap(blocked | unknown, resolution=0.1, origin=origin, unknown=unknown)


def _occupancy_msg(store, grid, ros1: bool, data=None):
    T = store.types
    f = occupancy_from_grid(grid)
    stamp = T["builtin_interfaces/msg/Time"](sec=12, nanosec=0)
    header = (T["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id="map") if ros1
              else T["std_msgs/msg/Header"](stamp=stamp, frame_id="map"))
    qx, qy, qz, qw = quaternion_from_yaw(f.origin[2])
    pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=f.origin[0], y=f.origin[1], z=0.0),
                                       orientation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw))
    info = T["nav_msgs/msg/MapMetaData"](map_load_time=stamp, resolution=f.resolution, width=f.width,
                                         height=f.height, origin=pose)
    return T["nav_msgs/msg/OccupancyGrid"](header=header, info=info,
                                           data=np.array(f.data if data is None else data, dtype=np.int8))


def _string_msg(store, text):
    return store.types["std_msgs/msg/String"](data=text)


def write_bag1(path, messages):
    """``messages``: (topic, msgtype, message) in time order."""
    with Writer1(path) as writer:
        conns = {}
        for k, (topic, msgtype, msg) in enumerate(messages):
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=STORE1)
            writer.write(conns[topic], (k + 1) * 1_000_000, STORE1.serialize_ros1(msg, msgtype))
    return path


def write_bag2(path, messages, storage=StoragePlugin.SQLITE3):
    with Writer2(path, version=9, storage_plugin=storage) as writer:
        conns = {}
        for k, (topic, msgtype, msg) in enumerate(messages):
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=STORE2)
            writer.write(conns[topic], (k + 1) * 1_000_000, STORE2.serialize_cdr(msg, msgtype))
    return path


OG = "nav_msgs/msg/OccupancyGrid"


def _same(a, b):
    assert np.array_equal(a.blocked, b.blocked)
    assert np.array_equal(a.unknown, b.unknown)
    assert a.resolution == pytest.approx(b.resolution) and a.origin == pytest.approx(b.origin)
    assert a.cell_to_world(4, 2) == pytest.approx(b.cell_to_world(4, 2))


def test_ros1_bag_round_trip(tmp_path):
    grid = _grid()
    path = write_bag1(tmp_path / "run.bag", [("/chatter", "std_msgs/msg/String", _string_msg(STORE1, "hi")),
                                              ("/map", OG, _occupancy_msg(STORE1, grid, True))])
    loaded = ibjps.load_map(path, topic="/map")
    _same(loaded, grid)
    assert loaded.name == "run"
    _same(ibjps.load_map(path), grid)  # the only OccupancyGrid topic is the default
    assert occupancy_topics(path) == {"/map": 1}
    # and a plan on it is the plan on the original
    free = np.argwhere(~grid.blocked)
    start, goal = tuple(free[0][::-1]), tuple(free[-1][::-1])
    a, b = ibjps.plan(grid, start, goal, "jps"), ibjps.plan(loaded, start, goal, "jps")
    assert a.found == b.found and np.array_equal(a.waypoints, b.waypoints)


@pytest.mark.parametrize("storage, name", [(StoragePlugin.SQLITE3, "db3"), (StoragePlugin.MCAP, "mcap")])
def test_ros2_bag_directory_and_storage_file(tmp_path, storage, name):
    grid = _grid(1)
    path = write_bag2(tmp_path / f"run_{name}", [("/map", OG, _occupancy_msg(STORE2, grid, False))], storage)
    _same(ibjps.load_map(path, topic="/map"), grid)  # the directory
    files = sorted(path.glob(f"*.{name}"))
    assert len(files) == 1
    _same(ibjps.load_map(files[0], topic="/map"), grid)  # the bare storage file


def test_last_message_by_default_and_index(tmp_path):
    first, second = _grid(2), _grid(3, origin=(0.0, 0.0, 0.0))
    path = write_bag1(tmp_path / "two.bag", [("/map", OG, _occupancy_msg(STORE1, first, True)),
                                              ("/map", OG, _occupancy_msg(STORE1, second, True))])
    _same(load_bag(path, topic="/map"), second)
    _same(load_bag(path, topic="/map", index=0), first)
    with pytest.raises(MapFormatError, match="2 message.*index 5 is out of range"):
        load_bag(path, topic="/map", index=5)


def test_options_reach_the_conversion(tmp_path):
    grid = _grid(4)
    path = write_bag1(tmp_path / "u.bag", [("/map", OG, _occupancy_msg(STORE1, grid, True))])
    free = ibjps.load_map(path, topic="/map", unknown="free", name="x")
    assert free.name == "x"
    assert np.array_equal(free.blocked, grid.blocked & ~grid.unknown)


def test_missing_topic_lists_the_occupancy_grid_topics(tmp_path):
    grid = _grid()
    path = write_bag1(tmp_path / "m.bag", [("/map", OG, _occupancy_msg(STORE1, grid, True)),
                                            ("/costmap", OG, _occupancy_msg(STORE1, grid, True)),
                                            ("/chatter", "std_msgs/msg/String", _string_msg(STORE1, "x"))])
    with pytest.raises(MapFormatError, match=r"no topic '/mapp'.*present: /costmap, /map") as info:
        ibjps.load_map(path, topic="/mapp")
    assert info.value.path == str(path)
    with pytest.raises(MapFormatError, match=r"'/chatter' holds std_msgs/msg/String.*/costmap, /map"):
        ibjps.load_map(path, topic="/chatter")
    with pytest.raises(MapFormatError, match=r"2 OccupancyGrid topics \(/costmap, /map\); choose one"):
        ibjps.load_map(path)


def test_no_occupancy_grid_and_no_message(tmp_path):
    path = write_bag1(tmp_path / "s.bag", [("/chatter", "std_msgs/msg/String", _string_msg(STORE1, "x"))])
    with pytest.raises(MapFormatError, match="no topic '/map'.*present: none"):
        ibjps.load_map(path, topic="/map")
    empty = tmp_path / "empty.bag"
    with Writer1(empty) as writer:
        writer.add_connection("/map", OG, typestore=STORE1)
    with pytest.raises(MapFormatError, match="'/map' has no message"):
        ibjps.load_map(empty, topic="/map")


def test_malformed_occupancy_grid_in_a_bag(tmp_path):
    grid = _grid()
    bad = _occupancy_msg(STORE1, grid, True, data=np.zeros(grid.n_cells - 3, np.int8))
    path = write_bag1(tmp_path / "bad.bag", [("/map", OG, bad)])
    with pytest.raises(MapFormatError, match=r"malformed OccupancyGrid on '/map'.*51 values but width x height"):
        ibjps.load_map(path, topic="/map")


def test_corrupt_and_missing_bags(tmp_path):
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)))
    with pytest.raises(MapFormatError, match="cannot read the bag"):
        ibjps.load_map(junk)
    with pytest.raises(MapFormatError, match="file not found"):
        ibjps.load_map(tmp_path / "absent.bag")
    (tmp_path / "folder.mcap").mkdir()
    with pytest.raises(MapFormatError, match="not a ROS 2 bag"):
        ibjps.load_map(tmp_path / "folder.mcap")


def test_clear_error_without_rosbags(tmp_path, monkeypatch):
    real_import = builtins.__import__

    def fake_import(name, *args, **kwargs):
        if name.startswith("rosbags"):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    path = write_bag1(tmp_path / "r.bag", [("/map", OG, _occupancy_msg(STORE1, _grid(), True))])
    monkeypatch.setattr(builtins, "__import__", fake_import)
    with pytest.raises(MapFormatError, match=r"needs the 'rosbags' package: pip install 'ibjps\[ros\]'"):
        ibjps.load_map(path)
