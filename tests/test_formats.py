"""Map formats: round trips, ROS map_server semantics, the shared MovingAI maps, malformed input."""

from __future__ import annotations

import math
import os
import re

import numpy as np
import pytest
from PIL import Image

from ibjps import GridMap, MapFormatError, load_map, save_map
from ibjps.grid.formats import (
    load_ascii,
    load_image,
    load_movingai,
    load_npy,
    load_rosmap,
    save_ascii,
    save_image,
    save_movingai,
    save_npy,
    save_rosmap,
)

# grid sizes (height, width) from /work/shared/data/movingai/SOURCES.md
SHARED_MAPS = {
    "dao/arena.map": (49, 49),
    "dao/den011d.map": (167, 247),
    "da2/ca_cave.map": (277, 183),
    "sc1/Aftershock.map": (512, 512),
    "bg512/AR0011SR.map": (512, 512),
    "maze/maze512-1-0.map": (512, 512),
    "maze/maze512-32-0.map": (512, 512),
    "random/random512-10-0.map": (512, 512),
    "random/random512-40-0.map": (512, 512),
    "room/8room_000.map": (512, 512),
    "room/32room_000.map": (512, 512),
    "street/Berlin_0_256.map": (256, 256),
    "street/Boston_0_512.map": (512, 512),
}


def _grid(seed=0, shape=(5, 7), **kw) -> GridMap:
    """A non-square random map (with at least one free and one blocked cell)."""
    rng = np.random.default_rng(seed)
    blocked = rng.random(shape) < 0.35
    blocked[0, 0], blocked[-1, -1] = True, False
    return GridMap(blocked, **kw)


def _pgm(rows) -> bytes:
    """A binary P5 PGM written by hand from a list of pixel rows (row 0 = top of the image)."""
    arr = np.asarray(rows, dtype=np.uint8)
    return f"P5\n{arr.shape[1]} {arr.shape[0]}\n255\n".encode("ascii") + arr.tobytes()


def _ros(tmp_path, pixels, name="m", image_bytes=None, **keys) -> os.PathLike:
    """Write ``name.pgm`` (hand-made) and ``name.yaml`` with map_server keys; returns the YAML path."""
    (tmp_path / f"{name}.pgm").write_bytes(image_bytes if image_bytes is not None else _pgm(pixels))
    doc = {"image": f"{name}.pgm", "resolution": 0.5, "origin": "[-1.0, 2.0, 0.0]", "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    doc.update(keys)
    text = "".join(f"{k}: {v}\n" for k, v in doc.items() if v is not None)
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return path


def _same(a: GridMap, b: GridMap):
    np.testing.assert_array_equal(a.blocked, b.blocked)
    assert a.shape == b.shape
    assert a.resolution == b.resolution
    assert a.origin == b.origin
    if a.unknown is None or b.unknown is None:
        assert a.unknown is None and b.unknown is None
    else:
        np.testing.assert_array_equal(a.unknown, b.unknown)


# ================================================================================== round trips
META = dict(resolution=0.05, origin=(-12.5, 3.25, 0.7853981633974483))


@pytest.mark.parametrize("ext", [".map", ".png", ".bmp", ".gif", ".tif", ".tiff", ".pgm", ".npy", ".txt",
                                 ".asc", ".grid"])
@pytest.mark.parametrize("shape", [(5, 7), (7, 5), (1, 9), (6, 6)])
def test_round_trip_options_formats(tmp_path, ext, shape):
    g = _grid(shape=shape, **META)
    path = tmp_path / f"m{ext}"
    save_map(g, path)
    back = load_map(path, **META)
    _same(g, back)
    assert back.name == "m"


@pytest.mark.parametrize("image_format", ["pgm", "png"])
@pytest.mark.parametrize("unknown", ["blocked", "free"])
def test_round_trip_rosmap(tmp_path, image_format, unknown):
    g = _grid(shape=(6, 9))
    mask = np.zeros(g.shape, bool)
    mask[2, 3:6] = True
    mask[5, 0] = True
    blocked = np.where(mask, unknown == "blocked", g.blocked)
    g = GridMap(blocked, unknown=mask, resolution=0.05, origin=(-1e-05, 3.7e20, -2.5))
    save_rosmap(g, tmp_path / "m.yaml", image_format=image_format)
    assert (tmp_path / f"m.{image_format}").is_file()
    back = load_map(tmp_path / "m.yaml", unknown=unknown)
    _same(g, back)


@pytest.mark.parametrize("value", [0.05, 0.1, 1 / 3, 1e-05, 2.0, 123456789.123, -0.0, 7e-300, 1e16])
def test_rosmap_floats_round_trip_exactly(tmp_path, value):
    res = abs(value) or 0.05
    g = _grid(resolution=res, origin=(value, -value, math.pi / 7))
    save_map(g, tmp_path / "m.yml")
    back = load_map(tmp_path / "m.yml")
    assert back.resolution == res and back.origin == g.origin


def test_rosmap_writes_map_server_trinary(tmp_path):
    blocked = np.array([[True, False], [False, False]])
    unknown = np.array([[False, False], [False, True]])
    save_rosmap(GridMap(blocked | unknown, unknown=unknown), tmp_path / "m.yaml")
    img = (tmp_path / "m.pgm").read_bytes()
    assert img == b"P5\n2 2\n255\n" + bytes([0, 254, 254, 205])
    text = (tmp_path / "m.yaml").read_text()
    assert "image: m.pgm\n" in text and "negate: 0\n" in text
    assert "occupied_thresh: 0.65\n" in text and "free_thresh: 0.196\n" in text


def test_rosmap_image_relative_to_yaml(tmp_path, monkeypatch):
    sub = tmp_path / "maps"
    sub.mkdir()
    g = _grid()
    save_map(g, sub / "office.yaml")
    monkeypatch.chdir(tmp_path)  # loading from elsewhere must still find the image next to the YAML
    _same(load_map("maps/office.yaml"), g)


def test_image_unknown_grey_round_trip(tmp_path):
    mask = np.zeros((4, 6), bool)
    mask[1, 1:4] = True
    g = GridMap(mask | _grid(shape=(4, 6)).blocked, unknown=mask)
    save_image(g, tmp_path / "u.png", mark_unknown=True)
    _same(load_image(tmp_path / "u.png", unknown="blocked"), g)
    # default writing keeps each cell as what it is and drops the mask
    save_image(g, tmp_path / "plain.png")
    plain = load_image(tmp_path / "plain.png")
    np.testing.assert_array_equal(plain.blocked, g.blocked)
    assert plain.unknown is None


def test_ascii_alphabet(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("#.@\n010  \r\n\n\n")
    g = load_ascii(p)
    np.testing.assert_array_equal(g.blocked, [[True, False, True], [False, True, False]])
    save_ascii(g, tmp_path / "b.txt", blocked_char="1", free_char="0")
    assert (tmp_path / "b.txt").read_text() == "101\n010\n"


def test_npy_int_arrays(tmp_path):
    np.save(tmp_path / "a.npy", np.array([[0, 3, 0], [-1, 0, 0]], dtype=np.int16))
    g = load_npy(tmp_path / "a.npy", resolution=0.1)
    np.testing.assert_array_equal(g.blocked, [[False, True, False], [True, False, False]])
    assert g.resolution == 0.1


def test_movingai_terrain_crlf_and_any_header_order(tmp_path):
    p = tmp_path / "t.map"
    p.write_bytes(b"type octile\r\nwidth 4\r\nheight 2\r\nmap\r\n.GS@\r\nOTW.\r\n\r\n\r\n")
    g = load_movingai(p, resolution=0.25)
    np.testing.assert_array_equal(g.blocked, [[False, False, False, True], [True, True, True, False]])
    assert g.resolution == 0.25 and g.shape == (2, 4)
    save_movingai(g, tmp_path / "o.map")
    assert (tmp_path / "o.map").read_text() == "type octile\nheight 2\nwidth 4\nmap\n...@\n@@@.\n"


# ================================================================================== map_server semantics
# a 4-row x 3-column image; values chosen around the default thresholds 0.65 / 0.196:
#   p = (255 - v) / 255:  0 -> 1.0 occ | 89 -> 0.651 occ | 90 -> 0.647 unk | 205 -> 0.19608 unk
#                         206 -> 0.192 free | 254 -> 0.004 free | 255 -> 0.0 free | 50 -> 0.804 occ
PIXELS = [[0, 254, 205],
          [89, 90, 206],
          [255, 50, 128],
          [254, 254, 0]]


def test_map_server_trinary_default(tmp_path):
    g = load_rosmap(_ros(tmp_path, PIXELS))
    occupied = np.array([[1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], bool)
    unknown = np.array([[0, 0, 1], [0, 1, 0], [0, 0, 1], [0, 0, 0]], bool)  # 128 -> 0.498 unknown
    np.testing.assert_array_equal(g.unknown, unknown)
    np.testing.assert_array_equal(g.blocked, occupied | unknown)  # unknown is blocked by default
    free = load_rosmap(_ros(tmp_path, PIXELS), unknown="free")
    np.testing.assert_array_equal(free.blocked, occupied)
    np.testing.assert_array_equal(free.unknown, unknown)


def test_map_server_negate(tmp_path):
    # negate: p = v / 255:  0 -> free | 254 -> occ | 205 -> 0.804 occ | 89 -> 0.349 unk | 90 -> 0.353 unk
    #                       206 -> occ | 255 -> occ | 50 -> 0.19608 unk | 128 -> 0.502 unk
    g = load_rosmap(_ros(tmp_path, PIXELS, negate=1), unknown="free")
    occupied = np.array([[0, 1, 1], [0, 0, 1], [1, 0, 0], [1, 1, 0]], bool)
    unknown = np.array([[0, 0, 0], [1, 1, 0], [0, 1, 1], [0, 0, 0]], bool)
    np.testing.assert_array_equal(g.blocked, occupied)
    np.testing.assert_array_equal(g.unknown, unknown)


def test_map_server_thresholds(tmp_path):
    # occupied_thresh 0.9: only p > 0.9 (v < 25.5) occupied; free_thresh 0.5: p < 0.5 (v > 127.5) free
    g = load_rosmap(_ros(tmp_path, PIXELS, occupied_thresh=0.9, free_thresh=0.5), unknown="free")
    occupied = np.array([[1, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 1]], bool)
    unknown = np.array([[0, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 0]], bool)  # 128 -> p 0.498 < 0.5 free
    np.testing.assert_array_equal(g.blocked, occupied)
    np.testing.assert_array_equal(g.unknown, unknown)


def test_map_server_thresholds_are_strict(tmp_path):
    # map_server's comparisons p > occupied_thresh and p < free_thresh are strict: a pixel whose p equals
    # either threshold is unknown
    p = (255 - 100) / 255
    g = load_rosmap(_ros(tmp_path, [[100]], occupied_thresh=repr(p)), unknown="free")
    assert g.unknown[0, 0] and not g.blocked[0, 0]
    g = load_rosmap(_ros(tmp_path, [[100]], free_thresh=repr(p)), unknown="free")
    assert g.unknown[0, 0]


def test_map_server_scale_and_alpha(tmp_path):
    # without alpha, scale mode reads like trinary for a boolean grid
    tri = load_rosmap(_ros(tmp_path, PIXELS))
    scale = load_rosmap(_ros(tmp_path, PIXELS, mode="scale"))
    _same(tri, scale)
    # with alpha, map_server averages it in for trinary but not for scale:
    # (60, 60, 60, 255): trinary avg 108.75 -> p 0.574 unknown; scale avg 60 -> p 0.765 occupied
    rgba = np.zeros((1, 2, 4), np.uint8)
    rgba[0, 0] = (60, 60, 60, 255)
    rgba[0, 1] = (255, 255, 255, 255)
    Image.fromarray(rgba).save(tmp_path / "a.png")
    (tmp_path / "a.yaml").write_text("image: a.png\nresolution: 1\nmode: trinary\n")
    (tmp_path / "b.yaml").write_text("image: a.png\nresolution: 1\nmode: scale\n")
    a = load_rosmap(tmp_path / "a.yaml", unknown="free")
    b = load_rosmap(tmp_path / "b.yaml", unknown="free")
    assert a.unknown[0, 0] and not a.blocked[0, 0] and not a.blocked[0, 1]
    assert b.unknown is None and b.blocked[0, 0] and not b.blocked[0, 1]


def test_map_server_raw(tmp_path):
    # raw: the value is occupancy in percent; >= 65 occupied, < 19.6 free, between and > 100 unknown
    g = load_rosmap(_ros(tmp_path, [[0, 19, 20, 64, 65, 100, 101, 255]], mode="raw"), unknown="free")
    np.testing.assert_array_equal(g.blocked, [[0, 0, 0, 0, 1, 1, 0, 0]])
    np.testing.assert_array_equal(g.unknown, [[0, 0, 1, 1, 0, 0, 1, 1]])
    # negate applies first (as map_server): 255 - v
    n = load_rosmap(_ros(tmp_path, [[255, 155, 0]], mode="raw", negate=1), unknown="free")
    np.testing.assert_array_equal(n.blocked, [[0, 1, 0]])
    np.testing.assert_array_equal(n.unknown, [[0, 0, 1]])


def test_map_server_colour_is_channel_average(tmp_path):
    # (255, 0, 0): channel average 85 -> p 0.667 occupied; (0, 255, 255): average 170 -> p 0.333 unknown
    rgb = np.array([[[255, 0, 0], [0, 255, 255], [255, 255, 255]]], np.uint8)
    Image.fromarray(rgb).save(tmp_path / "c.png")
    (tmp_path / "c.yaml").write_text("image: c.png\nresolution: 0.1\n")
    g = load_rosmap(tmp_path / "c.yaml", unknown="free")
    np.testing.assert_array_equal(g.blocked, [[True, False, False]])
    np.testing.assert_array_equal(g.unknown, [[False, True, False]])


def test_map_server_rows_and_world_metres(tmp_path):
    # a 4-row map; only image row 0, column 0 is black. Resolution 0.5, origin (-1, 2, 0).
    pixels = [[0, 254, 254], [254] * 3, [254] * 3, [254] * 3]
    g = load_rosmap(_ros(tmp_path, pixels))
    assert g.shape == (4, 3)
    assert g.blocked[0, 0] and g.blocked.sum() == 1  # image row 0 is our row 0 (the top)
    # by hand: x = -1 + (0 + 0.5) * 0.5 = -0.75; the top row's centre is 3.5 cells above the lower-left
    # corner: y = 2 + (4 - 0 - 0.5) * 0.5 = 3.75
    assert g.cell_to_world(0, 0) == pytest.approx((-0.75, 3.75))
    assert g.world_to_cell(-0.75, 3.75) == (0, 0)
    # the world point just above-right of the origin corner is the bottom-left cell (image row 3)
    assert g.world_to_cell(-0.99, 2.01) == (0, 3)
    # with yaw = 90 deg the same cell's centre: u = 0.25, v = 1.75 -> (-1 - 1.75, 2 + 0.25)
    r = load_rosmap(_ros(tmp_path, pixels, name="r", origin="[-1.0, 2.0, 1.5707963267948966]"))
    assert r.cell_to_world(0, 0) == pytest.approx((-2.75, 2.25))


# ================================================================================== plain images
def test_image_threshold_and_luminance(tmp_path):
    (tmp_path / "g.pgm").write_bytes(_pgm([[0, 127, 128, 255]]))
    np.testing.assert_array_equal(load_map(tmp_path / "g.pgm").blocked, [[1, 1, 0, 0]])
    np.testing.assert_array_equal(load_map(tmp_path / "g.pgm", threshold=0.0).blocked, [[0, 0, 0, 0]])
    np.testing.assert_array_equal(load_map(tmp_path / "g.pgm", threshold=1.0).blocked, [[1, 1, 1, 0]])
    # pure red has luminance 76 (ITU-R 601-2): dark, so blocked at the default threshold
    Image.fromarray(np.array([[[255, 0, 0], [255, 255, 0]]], np.uint8)).save(tmp_path / "c.png")
    np.testing.assert_array_equal(load_map(tmp_path / "c.png").blocked, [[True, False]])
    with pytest.raises(ValueError, match="threshold"):
        load_map(tmp_path / "g.pgm", threshold=1.5)


def test_jpeg_loads_but_is_not_written(tmp_path):
    img = np.full((8, 8), 255, np.uint8)
    img[:4] = 0
    Image.fromarray(img).save(tmp_path / "a.jpg", quality=95)
    g = load_map(tmp_path / "a.jpg")
    assert g.blocked[:4].all() and not g.blocked[4:].any()
    with pytest.raises(ValueError, match="lossy"):
        save_map(g, tmp_path / "b.jpeg")


# ================================================================================== shared MovingAI maps
@pytest.mark.parametrize("rel", sorted(SHARED_MAPS))
def test_shared_movingai_maps_load(movingai_dir, rel):
    g = load_map(movingai_dir / rel)
    assert g.shape == SHARED_MAPS[rel]
    assert g.resolution == 1.0 and g.origin == (0.0, 0.0, 0.0)
    assert 0 < g.free_share < 1
    # passable = '.', 'G', 'S' only; the others are blocked
    text = (movingai_dir / rel).read_text()
    rows = text.replace("\r", "").split("\n")[4:4 + g.height]
    expected = np.array([[c in ".GS" for c in row] for row in rows])
    np.testing.assert_array_equal(~g.blocked, expected)


def test_shared_map_round_trips_through_every_writer(movingai_dir, tmp_path):
    g = load_map(movingai_dir / "street" / "Berlin_0_256.map")
    for ext in (".map", ".yaml", ".png", ".npy", ".txt"):
        save_map(g, tmp_path / f"b{ext}")
        np.testing.assert_array_equal(load_map(tmp_path / f"b{ext}").blocked, g.blocked)


# ================================================================================== overwrite
@pytest.mark.parametrize("ext", [".map", ".yaml", ".png", ".pgm", ".npy", ".txt"])
def test_writers_refuse_to_overwrite(tmp_path, ext):
    g, other = _grid(0), _grid(1)
    path = tmp_path / f"m{ext}"
    save_map(g, path)
    before = path.read_bytes()
    with pytest.raises(FileExistsError, match=re.escape(str(path)) + ".*overwrite=True"):
        save_map(other, path)
    assert path.read_bytes() == before
    save_map(other, path, overwrite=True)
    np.testing.assert_array_equal(load_map(path).blocked, other.blocked)


def test_rosmap_refuses_when_only_the_image_exists(tmp_path):
    (tmp_path / "m.pgm").write_bytes(b"precious")
    with pytest.raises(FileExistsError, match="m.pgm"):
        save_rosmap(_grid(), tmp_path / "m.yaml")
    assert not (tmp_path / "m.yaml").exists()
    assert (tmp_path / "m.pgm").read_bytes() == b"precious"


# ================================================================================== malformed input
GOOD_MAP = "type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n"
ANY_LINE = "any"  # binary garbage: the line is reported when meaningful (invalid UTF-8), not checked
RANDOM = bytes(np.random.default_rng(7).integers(0, 256, 600, dtype=np.uint8))

# (file name, content, expected line or None, regex the message must match)
MALFORMED = [
    ("empty.map", b"", None, "empty"),
    ("blank.map", b"\n\n  \n", None, "empty"),
    ("truncated.map", b"type octile\nheight 3\nwidth 3\nmap\n...\n...\n", 7, "truncated.*height 3"),
    ("width.map", b"type octile\nheight 2\nwidth 3\nmap\n...\n....\n", 6, "4 characters.*width 3"),
    ("extra.map", GOOD_MAP.encode() + b"...\n", 7, "more rows"),
    ("header.map", b"type octile\nheigth 2\nwidth 3\nmap\n...\n...\n", 2, "bad header"),
    ("noheight.map", b"type octile\nwidth 3\nmap\n...\n", 3, "height"),
    ("nonint.map", b"type octile\nheight two\nwidth 3\nmap\n...\n", 2, "integer"),
    ("type.map", b"type hex\nheight 1\nwidth 3\nmap\n...\n", 1, "type"),
    ("nomap.map", b"type octile\nheight 1\nwidth 3\n", 3, "no 'map'"),
    ("char.map", b"type octile\nheight 2\nwidth 3\nmap\n...\n.X.\n", 6, "'X' at column 2"),
    ("unicode.map", "type octile\nheight 1\nwidth 3\nmap\n.\u00e9.\n".encode(), 5, "unknown map character"),
    ("garbage.map", RANDOM, ANY_LINE, "binary|UTF-8"),
    ("latin1.map", b"type octile\nheight 1\nwidth 3\nmap\n.\xe9.\n", 5, "UTF-8"),
    ("huge.map", b"type octile\nheight 100000\nwidth 100000\nmap\n", 4, "exceeds the limit"),
    ("zero.map", b"type octile\nheight 0\nwidth 3\nmap\n", 2, "positive"),
    ("garbage.png", RANDOM, None, "cannot read"),
    ("empty.png", b"", None, "empty"),
    ("truncated.png", None, None, "corrupt|truncated|cannot read"),  # filled in below
    ("huge.pgm", b"P5\n60000 60000\n255\n", None, "exceeds the limit"),
    ("garbage.npy", RANDOM, None, "not a valid .npy"),
    ("cube.npy", None, None, "2-D"),
    ("float.npy", None, None, "bool or integer"),
    ("width.txt", b"...\n..\n", 2, "2 characters"),
    ("char.txt", b"..#\n.x.\n", 2, "'x' at column 2"),
    ("empty.txt", b"", None, "empty"),
    ("yaml_syntax.yaml", b"image: m.pgm\nresolution: [0.5\norigin: [0, 0, 0]\n", 3, "invalid YAML"),
    ("yaml_list.yaml", b"- image\n- resolution\n", 1, "mapping"),
    ("no_image.yaml", b"resolution: 0.5\n", None, "missing required key 'image'"),
    ("no_res.yaml", b"image: m.pgm\n", None, "missing required key 'resolution'"),
    ("missing_img.yaml", b"resolution: 0.5\nimage: nothere.pgm\n", 2, "not found"),
    ("neg_res.yaml", b"image: m.pgm\nresolution: -0.5\n", 2, "positive"),
    ("zero_res.yaml", b"image: m.pgm\nresolution: 0\n", 2, "positive"),
    ("str_res.yaml", b"image: m.pgm\nresolution: fine\n", 2, "number"),
    ("nan_origin.yaml", b"image: m.pgm\nresolution: 0.5\norigin: [0.0, .nan, 0.0]\n", 3, "finite"),
    ("short_origin.yaml", b"image: m.pgm\nresolution: 0.5\norigin: [1.0]\n", 3, "origin"),
    ("occ_range.yaml", b"image: m.pgm\nresolution: 0.5\noccupied_thresh: 1.5\n", 3, r"\[0, 1\]"),
    ("free_range.yaml", b"image: m.pgm\nresolution: 0.5\nfree_thresh: -0.1\n", 3, r"\[0, 1\]"),
    ("free_ge_occ.yaml", b"image: m.pgm\nresolution: 0.5\nfree_thresh: 0.7\noccupied_thresh: 0.6\n", 3,
     "below occupied"),
    ("negate.yaml", b"image: m.pgm\nresolution: 0.5\nnegate: 2\n", 3, "negate"),
    ("mode.yaml", b"image: m.pgm\nresolution: 0.5\nmode: fuzzy\n", 3, "mode"),
    ("garbage.yaml", RANDOM, ANY_LINE, "binary|UTF-8"),
    ("unknown.ext", b"...", None, r"unsupported.*\.map.*\.yaml"),
    ("arena.map.scen", b"version 1\n", None, "load_scenarios"),
    ("recorded.bag", b"#ROSBAG V2.0\n", None, "cannot read the bag"),
]


def _write_malformed(tmp_path, name, content):
    path = tmp_path / name
    if name == "truncated.png":
        buf = tmp_path / "full.png"
        Image.fromarray(np.zeros((64, 64), np.uint8) + np.arange(64, dtype=np.uint8)).save(buf)
        content = buf.read_bytes()[:-40]
    elif name == "cube.npy":
        np.save(path, np.zeros((2, 2, 2), bool))
        return path
    elif name == "float.npy":
        np.save(path, np.zeros((2, 2)))
        return path
    path.write_bytes(content)
    if name.endswith(".yaml") and name != "missing_img.yaml":
        (tmp_path / "m.pgm").write_bytes(_pgm([[0, 254]]))
    return path


@pytest.mark.parametrize("name, content, line, pattern", MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_input(tmp_path, name, content, line, pattern):
    path = _write_malformed(tmp_path, name, content)
    with pytest.raises(MapFormatError) as info:
        load_map(path)
    err = info.value
    assert err.path == str(path)
    assert str(path) in str(err)
    if line != ANY_LINE:
        assert err.line == line, str(err)
    if line not in (None, ANY_LINE):
        assert f"{path}:{line}:" in str(err)
    assert re.search(pattern, str(err)), str(err)


def test_missing_file_is_a_map_format_error(tmp_path):
    for name in ("nothere.map", "nothere.yaml", "nothere.png", "nothere.npy", "nothere.txt"):
        with pytest.raises(MapFormatError, match="not found") as info:
            load_map(tmp_path / name)
        assert info.value.path == str(tmp_path / name)
    with pytest.raises(MapFormatError, match="directory"):
        load_movingai(tmp_path)


def test_max_cells_option(tmp_path):
    (tmp_path / "m.map").write_text(GOOD_MAP)
    with pytest.raises(MapFormatError, match="6 cells exceeds the limit of 5") as info:
        load_map(tmp_path / "m.map", max_cells=5)
    assert info.value.line == 4  # the header's 'map' line
    assert load_map(tmp_path / "m.map", max_cells=6).n_cells == 6
    (tmp_path / "m.pgm").write_bytes(_pgm(np.zeros((3, 3))))
    with pytest.raises(MapFormatError, match="limit of 8"):
        load_map(tmp_path / "m.pgm", max_cells=8)
    np.save(tmp_path / "m.npy", np.zeros((3, 3), bool))
    with pytest.raises(MapFormatError, match="limit of 8"):
        load_map(tmp_path / "m.npy", max_cells=8)


def test_yaml_pointing_to_garbage_image_names_the_image(tmp_path):
    (tmp_path / "m.pgm").write_bytes(RANDOM)
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.5\n")
    with pytest.raises(MapFormatError) as info:
        load_map(tmp_path / "m.yaml")
    assert info.value.path == str(tmp_path / "m.pgm")


def test_unsupported_write_extension(tmp_path):
    with pytest.raises(ValueError, match="supported"):
        save_map(_grid(), tmp_path / "m.xyz")
    with pytest.raises(TypeError, match="GridMap"):
        save_movingai(np.zeros((2, 2), bool), tmp_path / "m.map")
    with pytest.raises(ValueError, match="image_format"):
        save_rosmap(_grid(), tmp_path / "m.yaml", image_format="bmp")
    assert not (tmp_path / "m.yaml").exists()


def test_bad_options(tmp_path):
    (tmp_path / "m.map").write_text(GOOD_MAP)
    for opts in ({"resolution": 0}, {"resolution": -1.0}, {"origin": (0, math.nan)}, {"max_cells": 0}):
        with pytest.raises(ValueError):
            load_map(tmp_path / "m.map", **opts)
    save_npy(_grid(), tmp_path / "m.npy")
    with pytest.raises(ValueError, match="unknown="):
        load_rosmap(_ros(tmp_path, [[0]]), unknown="maybe")
