"""Scenarios: a known map, start and goal, and what the robot was not told about.

* :func:`paper30` -- the paper's Sec. 4.3 experiment (Fig. 12) on the bundled 30x30 map: two static
  obstacles added on the first global path and one moving obstacle shuttling from A to B across it.
* :func:`random_scenario` -- a seeded random scenario on a bundled map: 1-4 unknown static obstacles on the
  path, 1-3 moving obstacles crossing it at up to the robot's top speed; the suite is many of them.

Unknown static obstacles are single cells taken from the global path the robot will first plan, so they
really block it; a placement that would disconnect start and goal is skipped. A moving obstacle's track is
perpendicular to the path at a random point, free of every static obstacle (known or not), away from
the start and the goal, and far enough from the other moving obstacles' tracks that no two of them ever
touch (solid bodies do not pass through each other).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ibjps import maps
from ibjps.grid.gridmap import GridMap
from ibjps.local.navigator import densify
from ibjps.sim.world import Laser, MovingObstacle, World


@dataclass(frozen=True)
class SimScenario:
    """Everything a run needs. Poses and points in world metres; ``unknown_cells`` (K, 2) cells (x, y)."""

    name: str
    grid: GridMap = field(repr=False)
    start_pose: tuple[float, float, float]
    goal_xy: tuple[float, float]
    unknown_cells: np.ndarray = field(default_factory=lambda: np.empty((0, 2), dtype=np.int64), repr=False)
    moving: tuple[MovingObstacle, ...] = ()
    max_time_s: float = 120.0
    seed: int | None = None
    laser: Laser = field(default_factory=Laser)

    def world(self) -> World:
        return World(self.grid, self.unknown_cells, self.moving, self.laser)


def _first_path(grid: GridMap, start_cell, goal_cell, algorithm="ibjps") -> np.ndarray:
    """The smoothed global path the robot will plan first (world metres, dense)."""
    from ibjps.path.smooth import smooth
    from ibjps.planner import plan

    res = plan(grid, start_cell, goal_cell, algorithm)
    if not res.found:
        raise ValueError(f"no path from {start_cell} to {goal_cell} on {grid.name or 'the map'}")
    return densify(smooth(res, grid).points, grid.resolution / 4)


def _reachable(grid: GridMap, blocked: np.ndarray, a, b) -> bool:
    from scipy import ndimage

    labels, _ = ndimage.label(~blocked)
    return labels[a[1], a[0]] != 0 and labels[a[1], a[0]] == labels[b[1], b[0]]


def _place_static(grid, path_xy, fractions, start_cell, goal_cell, keep_away_m) -> np.ndarray:
    """Cells of the path at the given arc fractions (skipping those near start/goal or disconnecting)."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path_xy, axis=0).T))])
    blocked = grid.blocked.copy()
    sx, sy = grid.cell_to_world(*start_cell)
    gx, gy = grid.cell_to_world(*goal_cell)
    cells = []
    for f in fractions:
        i = int(np.searchsorted(s, f * s[-1]))
        for j in list(range(i, len(s))) + list(range(i - 1, -1, -1)):  # nearest usable point, forward first
            x, y = path_xy[j]
            if math.hypot(x - sx, y - sy) < keep_away_m or math.hypot(x - gx, y - gy) < keep_away_m:
                continue
            c = grid.world_to_cell(x, y)
            if blocked[c[1], c[0]] or c in cells:
                continue
            blocked[c[1], c[0]] = True
            if _reachable(grid, blocked, start_cell, goal_cell):
                cells.append(c)
                break
            blocked[c[1], c[0]] = False
    return np.array(cells, dtype=np.int64).reshape(-1, 2)


def _crossing(grid, truth_blocked, path_xy, fraction, half_m, max_half_len_m, avoid_xy, avoid_m, others=()):
    """A track A-B perpendicular to the path at ``fraction`` of its length, as long as free space allows
    (up to ``max_half_len_m`` each side); None when there is no room, or when a square of half side
    ``half_m`` on it could touch one on an earlier track (``others``: (points, half side) pairs)."""
    from ibjps.local.costmap import LocalMap

    truth = LocalMap(grid.replace(blocked=truth_blocked))
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path_xy, axis=0).T))])
    i = min(len(s) - 2, int(np.searchsorted(s, fraction * s[-1])))
    p = path_xy[i]
    d = path_xy[i + 1] - path_xy[i]
    n = np.array([-d[1], d[0]]) / (np.hypot(*d) or 1.0)
    step = grid.resolution / 10
    ends = []
    for sign in (1.0, -1.0):
        L = 0.0
        while L + step <= max_half_len_m:
            q = p + sign * (L + step) * n
            if truth.clearance([q], cap_m=2 * half_m + 1)[0] < half_m * math.sqrt(2) + 0.02:
                break
            L += step
        ends.append(p + sign * L * n)
    a, b = ends
    if np.hypot(*(b - a)) < 1.0:
        return None
    track = densify(np.array([a, b]), step)
    for ax, ay in avoid_xy:
        if np.min(np.hypot(track[:, 0] - ax, track[:, 1] - ay)) < avoid_m:
            return None
    # solid bodies do not pass through each other: squares on tracks closer than their circumscribed circles
    # may meet (in 50 of the 60 such scenarios of the suite's seven sets they did within 300 s), and a laser
    # then sees one body where there are two. The gap is taken between points a tenth of a cell apart
    for pts, other_half in others:
        gap = np.hypot(track[:, None, 0] - pts[None, :, 0], track[:, None, 1] - pts[None, :, 1]).min()
        if gap < (half_m + other_half) * math.sqrt(2):
            return None
    return (float(a[0]), float(a[1])), (float(b[0]), float(b[1]))


def _start_yaw(path_xy) -> float:
    k = min(len(path_xy) - 1, 4)
    d = path_xy[k] - path_xy[0]
    return float(math.atan2(d[1], d[0]))


def paper30(v_max: float = 1.5) -> SimScenario:
    """The paper's Sec. 4.3 / Fig. 12 experiment on the bundled 30x30 map."""
    grid = maps.bundled("complex30")
    start_cell, goal_cell = maps.default_query("complex30")
    path = _first_path(grid, start_cell, goal_cell)
    unknown = _place_static(grid, path, (0.3, 0.62), start_cell, goal_cell, keep_away_m=3.0)
    truth = grid.blocked.copy()
    truth[unknown[:, 1], unknown[:, 0]] = True
    sx, sy = grid.cell_to_world(*start_cell)
    gx, gy = grid.cell_to_world(*goal_cell)
    track = None
    for fraction in (0.47, 0.42, 0.52, 0.37, 0.57, 0.32):  # the middle of the path, where there is room
        track = _crossing(grid, truth, path, fraction, 0.3, 3.0, [(sx, sy), (gx, gy)], 3.0)
        if track is not None:
            break
    moving = () if track is None else (MovingObstacle(track[0], track[1], speed_mps=0.6 * v_max / 1.5,
                                                      half_size_m=0.3),)
    return SimScenario("paper30", grid, (sx, sy, _start_yaw(path)), (gx, gy), unknown, moving,
                       max_time_s=120.0, seed=None)


def random_scenario(seed: int, grid: GridMap | None = None, v_max: float = 1.5) -> SimScenario:
    """A seeded random scenario (see the module doc) on ``grid``, or on a bundled map chosen by the seed.
    The same seed (and map) gives the same scenario."""
    rng = np.random.default_rng(seed)
    if grid is None:
        names = maps.names()
        grid = maps.bundled(names[int(rng.integers(len(names)))])
    name = grid.name or "map"
    free = np.argwhere(~grid.blocked)[:, ::-1]  # (x, y)
    labels, _ = grid.connected_components()
    diag = math.hypot(grid.width, grid.height) * grid.resolution
    if len(free) < 2:
        raise ValueError(f"{name}: a scenario needs at least two free cells")
    for _ in range(200):
        a, b = free[rng.integers(len(free), size=2)]
        a, b = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
        if labels[a[1], a[0]] != labels[b[1], b[0]]:
            continue
        if math.dist(grid.cell_to_world(*a), grid.cell_to_world(*b)) >= 0.45 * diag:
            break
    else:
        raise ValueError(f"{name}: no connected start and goal {0.45 * diag:.1f} m or more apart found")
    path = _first_path(grid, a, b)
    n_static = int(rng.integers(1, 5))
    unknown = _place_static(grid, path, np.sort(rng.uniform(0.2, 0.85, n_static)), a, b, keep_away_m=3.0)
    truth = grid.blocked.copy()
    truth[unknown[:, 1], unknown[:, 0]] = True
    sx, sy = grid.cell_to_world(*a)
    gx, gy = grid.cell_to_world(*b)
    moving = []
    for _ in range(int(rng.integers(1, 4))):
        others = [(densify(np.array([m.a, m.b]), grid.resolution / 10), m.half_size_m) for m in moving]
        for _attempt in range(10):
            half = float(rng.uniform(0.2, 0.35))
            track = _crossing(grid, truth, path, float(rng.uniform(0.15, 0.85)), half, float(rng.uniform(1.5, 4.0)),
                              [(sx, sy), (gx, gy)], 2.5, others)
            if track is not None:
                L = math.dist(*track)
                speed = float(rng.uniform(0.2, 1.0) * v_max)
                moving.append(MovingObstacle(track[0], track[1], speed, half, float(rng.uniform(0, 2 * L / speed))))
                break
    s = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
    yaw = float(rng.uniform(-math.pi, math.pi))
    return SimScenario(f"random-{seed}", grid, (sx, sy, yaw), (gx, gy), unknown, tuple(moving),
                       max_time_s=30.0 + 4.0 * s / v_max, seed=seed)


SCENARIOS = {"paper30": paper30}


def scenario(name: str, grid: GridMap | None = None, v_max: float = 1.5) -> SimScenario:
    """A named scenario (``paper30``, on its own map) or ``random-SEED`` (on ``grid`` if given)."""
    if name in SCENARIOS:
        return SCENARIOS[name](v_max=v_max)
    if name.startswith("random-") and name[7:].isdigit():
        return random_scenario(int(name[7:]), grid, v_max=v_max)
    raise ValueError(f"unknown scenario {name!r}; valid: {', '.join(SCENARIOS)} or random-SEED (e.g. random-7)")
