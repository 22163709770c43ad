"""The path figure (ibjps.viz.paths): written, and the path, searched cells and map where they belong."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from matplotlib.colors import to_rgb
from PIL import Image

import ibjps
from ibjps import maps
from ibjps.viz import draw_plan, save_map_png, save_plan_png, style

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _rgb255(colour) -> np.ndarray:
    return np.round(np.array(to_rgb(colour)) * 255)


def _mask(image: np.ndarray, colour, tol: float = 12) -> np.ndarray:
    return np.all(np.abs(image[..., :3].astype(float) - _rgb255(colour)) <= tol, axis=-1)


@pytest.fixture(scope="module")
def query():
    grid = maps.bundled("complex50")
    start, goal = maps.default_query("complex50")
    return grid, start, goal


@pytest.fixture(scope="module", params=["jps", "ibjps"])
def planned(request, query):
    grid, start, goal = query
    return grid, ibjps.plan(grid, start, goal, request.param)


def _render(ax) -> np.ndarray:
    fig = ax.figure
    fig.tight_layout()
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())


def _pixel(ax, image, x, y):
    """The RGB of data point (x, y) on the rendered canvas."""
    px, py = ax.transData.transform((x, y))
    return image[int(round(image.shape[0] - py)), int(round(px)), :3]


def test_png_is_written(tmp_path, planned):
    grid, res = planned
    path = save_plan_png(grid, res, tmp_path / "plan.png")
    assert path == tmp_path / "plan.png"
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 10_000
    with Image.open(path) as im:
        assert min(im.size) > 300


def test_the_path_colour_appears_in_the_png(tmp_path, planned):
    """Against the same map drawn without a plan, the PNG gains at least as many path-coloured pixels as the
    path is long on screen (the start marker is red too, so only the difference counts)."""
    grid, res = planned
    with_path = np.asarray(Image.open(save_plan_png(grid, res, tmp_path / "plan.png", title="")).convert("RGB"))
    bare = np.asarray(Image.open(save_map_png(grid, tmp_path / "map.png", start=res.start, goal=res.goal))
                      .convert("RGB"))
    assert with_path.shape == bare.shape
    gained = _mask(with_path, style.PATH).sum() - _mask(bare, style.PATH).sum()
    cell_px = with_path.shape[1] / (grid.width + 12)  # a generous lower bound of a cell's size in pixels
    assert gained > res.length * cell_px


def test_path_searched_cells_and_map_are_where_they_belong(planned):
    grid, res = planned
    ax = draw_plan(grid, res)
    image = _render(ax)
    wps = res.waypoints
    # the middle of the longest segment is drawn in the path colour
    seg = np.hypot(*np.diff(wps, axis=0).T)
    k = int(np.argmax(seg))
    mid = (wps[k] + wps[k + 1]) / 2
    assert np.abs(_pixel(ax, image, *mid) - _rgb255(style.PATH)).max() <= 12
    # searched cells away from the path are grey squares; a free unsearched cell away from it is white
    near = {tuple(c) for c in res.cells().tolist()}
    far = lambda c: all(max(abs(c[0] - a), abs(c[1] - b)) > 2 for a, b in near)  # noqa: E731
    open_far = [c for c in res.open_cells.tolist() if far(c) and tuple(c) not in (res.start, res.goal)]
    assert open_far, "no searched cell away from the path to look at"
    for c in open_far[:10]:
        assert np.abs(_pixel(ax, image, *c) - _rgb255(style.JUMP_POINT)).max() <= 12, c
    opened = {tuple(c) for c in res.open_cells.tolist()}
    free_far = [(x, y) for y, x in np.argwhere(~grid.blocked) if (x, y) not in opened and far((x, y))]
    for c in free_far[:10]:
        assert np.abs(_pixel(ax, image, *c) - _rgb255(style.FREE)).max() <= 12, c
    y, x = np.argwhere(grid.blocked)[0]
    assert np.abs(_pixel(ax, image, x, y) - _rgb255(style.OBSTACLE)).max() <= 12


def test_path_line_goes_through_the_waypoints(planned):
    grid, res = planned
    ax = draw_plan(grid, res)
    lines = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-" and ln.get_marker() in ("None", "", None)]
    assert any(np.array_equal(ln.get_xydata(), res.waypoints) for ln in lines)
    assert res.algorithm in ax.get_title() and f"{res.length:.2f}" in ax.get_title()


def test_show_open_false_leaves_searched_cells_white(query):
    grid, start, goal = query
    res = ibjps.plan(grid, start, goal, "astar")
    ax = draw_plan(grid, res, show_open=False, title="")
    image = _render(ax)
    near = {tuple(c) for c in res.cells().tolist()}
    c = next(c for c in res.open_cells.tolist() if all(max(abs(c[0] - a), abs(c[1] - b)) > 2 for a, b in near))
    assert np.abs(_pixel(ax, image, *c) - _rgb255(style.FREE)).max() <= 12
    assert ax.get_title() == ""
    # with them, A*'s generated cells are the lighter grey of the paper's Fig. 13
    ax = draw_plan(grid, res)
    assert np.abs(_pixel(ax, _render(ax), *c) - _rgb255(style.EXPANDED)).max() <= 12


def test_show_raw_adds_the_unpruned_path(query):
    grid, start, goal = query
    res = ibjps.plan(grid, start, goal, "ibjps")
    assert not np.array_equal(res.raw_waypoints, res.waypoints)
    plain = draw_plan(grid, res)
    raw = draw_plan(grid, res, show_raw=True)
    dashed = [ln for ln in raw.get_lines() if ln.get_linestyle() == "--"]
    assert len(raw.get_lines()) == len(plain.get_lines()) + 1
    assert len(dashed) == 1 and np.array_equal(dashed[0].get_xydata(), res.raw_waypoints)


def test_no_path_still_draws(tmp_path):
    blocked = np.zeros((10, 12), dtype=bool)
    blocked[:, 6] = True
    grid = ibjps.GridMap(blocked)
    res = ibjps.plan(grid, (1, 1), (10, 8), "jps")
    assert not res.found
    ax = draw_plan(grid, res)
    assert "no path" in ax.get_title()
    assert not any(len(ln.get_xydata()) > 1 for ln in ax.get_lines())  # markers only, no path line
    assert save_plan_png(grid, res, tmp_path / "none.png").stat().st_size > 1000
    if "matplotlib.pyplot" in sys.modules:  # nothing was opened through pyplot
        assert not sys.modules["matplotlib.pyplot"].get_fignums()
