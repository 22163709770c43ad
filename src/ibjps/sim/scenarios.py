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

Scenario families (:func:`scenario_family`, ``FAMILIES``; ``FAMILY-SEED`` names, e.g. ``crowd-7``):

* ``shuttles`` -- :func:`random_scenario`: squares shuttling across the path, 1-4 unknown cells on it
  (``random-SEED`` is another name for ``shuttles-SEED``).
* ``wanderers`` -- on a bundled map, 2-5 disc agents (radius 0.2-0.35 m) walking random waypoints, each leg
  at 0.3-1.2 m/s, pausing 0-3 s at each, ignoring the robot; plus 0-3 unknown cells on the path.
* ``crowd`` -- a generated hall (0.1 m cells) with a few pillars and 4-8 *reactive* agents (RVO, avoiding
  each other and the robot) going from goal to goal.
* ``corridor`` -- a generated straight corridor 1.5-2.5 m wide (0.1 m cells) with side branches: agents
  coming head-on and agents walking the robot's way more slowly (to be overtaken), each keeping to a lane.
* ``doorway`` -- a generated room split by a wall with one or two doorways; people walk through a doorway
  and stop in it for 2-5 s before going on.
* ``static`` -- on a bundled map, unknown static obstacles only: single cells and boxes of several cells,
  on the path and beside it; nothing moves.

Every family scenario is solvable: :func:`~ibjps.sim.oracle.earliest_arrival` (the omniscient robot, with
the default robot's radius and goal tolerance; for reactive agents an approximation: their motion without
the robot) reaches the goal within the time limit. A draw that fails is drawn again from a generator seeded
with ``(seed, attempt)``, so the scenario of a seed is still always the same; ``SimScenario.redraws`` says
how many draws were thrown away. Agents start at least :data:`AGENT_KEEP_AWAY_M` from the start and the
goal, and clear of walls and of each other. The time limit is ``30 s + 4 x (first path length) / v_max``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ibjps import maps
from ibjps.grid.gridmap import GridMap
from ibjps.local.costmap import LocalMap
from ibjps.local.global_path import resample_polyline
from ibjps.local.params import DWAParams
from ibjps.local.robot import FourWheelDiffDrive
from ibjps.path.metrics import arc_lengths, path_length
from ibjps.path.smooth import smooth
from ibjps.planner import plan
from ibjps.sim.oracle import earliest_arrival
from ibjps.sim.world import REACTIVE, WAYPOINTS, Agent, Laser, MovingObstacle, World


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
    #: the family it was drawn from ("" for paper30), and how many unsolvable draws were thrown away first.
    family: str = ""
    redraws: int = 0
    #: the omniscient robot's arrival time (default robot), s; None when not computed.
    oracle_time_s: float | None = None

    def world(self) -> World:
        """A fresh world; the laser's noise is seeded with the scenario's seed."""
        return World(self.grid, self.unknown_cells, self.moving, self.laser, self.seed or 0)


def _first_path(grid: GridMap, start_cell, goal_cell, algorithm="ibjps") -> np.ndarray:
    """The smoothed global path the robot will plan first (world metres, dense)."""
    res = plan(grid, start_cell, goal_cell, algorithm)
    if not res.found:
        raise ValueError(f"no path from {start_cell} to {goal_cell} on {grid.name or 'the map'}")
    return resample_polyline(smooth(res, grid).points, grid.resolution / 4)


def _reachable(grid: GridMap, blocked: np.ndarray, a, b) -> bool:
    labels, _ = ndimage.label(~blocked)
    return labels[a[1], a[0]] != 0 and labels[a[1], a[0]] == labels[b[1], b[0]]


def _place_static(grid, path_xy, fractions, start_cell, goal_cell, keep_away_m) -> np.ndarray:
    """Cells of the path at the given arc fractions (skipping those near start/goal or disconnecting)."""
    s = arc_lengths(path_xy)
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
    truth = LocalMap(grid.replace(blocked=truth_blocked))
    s = arc_lengths(path_xy)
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
    track = resample_polyline(np.array([a, b]), step)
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
    The same seed (and map) gives the same scenario. (Not checked for solvability: see
    :func:`scenario_family`.)"""
    return _shuttles(np.random.default_rng(seed), seed, grid, v_max)


def _shuttles(rng, seed, grid, v_max) -> SimScenario:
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
        others = [(resample_polyline(np.array([m.a, m.b]), grid.resolution / 10), m.half_size_m) for m in moving]
        for _attempt in range(10):
            half = float(rng.uniform(0.2, 0.35))
            track = _crossing(grid, truth, path, float(rng.uniform(0.15, 0.85)), half, float(rng.uniform(1.5, 4.0)),
                              [(sx, sy), (gx, gy)], 2.5, others)
            if track is not None:
                L = math.dist(*track)
                speed = float(rng.uniform(0.2, 1.0) * v_max)
                moving.append(MovingObstacle(track[0], track[1], speed, half, float(rng.uniform(0, 2 * L / speed))))
                break
    s = path_length(path)
    yaw = float(rng.uniform(-math.pi, math.pi))
    return SimScenario(f"random-{seed}", grid, (sx, sy, yaw), (gx, gy), unknown, tuple(moving),
                       max_time_s=30.0 + 4.0 * s / v_max, seed=seed)


# ---------------------------------------------------------------------------------------------- families
#: agents start at least this far from the robot's start and goal, m.
AGENT_KEEP_AWAY_M = 1.0
#: unknown static obstacles keep this far from the start and goal, m.
STATIC_KEEP_AWAY_M = 3.0
#: people's radii, m, and the gap kept between agents placed at the start, m.
PERSON_RADIUS_M = (0.2, 0.35)
AGENT_START_GAP_M = 0.3
#: margin an agent's route keeps from walls beyond its radius, m.
ROUTE_MARGIN_M = 0.1
#: resolution of the generated maps, m per cell, and their walls' thickness, m.
GENERATED_RES_M = 0.1
WALL_M = 0.2
#: the time limit: this much plus TIME_PER_PATH_FACTOR x the first path's length at v_max, s.
TIME_BASE_S = 30.0
TIME_PER_PATH_FACTOR = 4.0
#: draws of a family scenario before giving up on a seed.
MAX_DRAWS = 20
#: a person heads straight at a doorway from this far before it and leaves it as far, m.
DOOR_APPROACH_M = 1.0
#: route points per agent (the route is walked there and back, so it never ends).
ROUTE_POINTS = 12


def _time_limit(path_xy, v_max) -> float:
    return TIME_BASE_S + TIME_PER_PATH_FACTOR * path_length(path_xy) / v_max


def _bundled_start_goal(rng, grid):
    """A bundled map (unless ``grid``) and two connected free cells at least 0.45 of its diagonal apart."""
    if grid is None:
        names = maps.names()
        grid = maps.bundled(names[int(rng.integers(len(names)))])
    free = np.argwhere(~grid.blocked)[:, ::-1]
    labels, _ = grid.connected_components()
    diag = math.hypot(grid.width, grid.height) * grid.resolution
    for _ in range(200):
        a, b = free[rng.integers(len(free), size=2)]
        a, b = (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))
        if labels[a[1], a[0]] == labels[b[1], b[0]] and \
                math.dist(grid.cell_to_world(*a), grid.cell_to_world(*b)) >= 0.45 * diag:
            return grid, a, b
    raise ValueError(f"{grid.name or 'map'}: no connected start and goal {0.45 * diag:.1f} m or more apart found")


def _segment_clear(truth, a, b, r) -> bool:
    pts = resample_polyline(np.array([a, b], dtype=float), 0.05)
    return bool(np.min(truth.clearance(pts, cap_m=r + ROUTE_MARGIN_M + 0.1)) >= r + ROUTE_MARGIN_M)


def _random_point(rng, truth, r, tries=200):
    """A point of free space at least r + ROUTE_MARGIN_M from every wall (None if none found)."""
    free = np.argwhere(~truth.blocked)[:, ::-1]
    grid = truth.grid
    for _ in range(tries):
        c = free[rng.integers(len(free))]
        x, y = grid.cell_to_world(*c)
        p = (x + float(rng.uniform(-0.5, 0.5)) * grid.resolution, y + float(rng.uniform(-0.5, 0.5)) * grid.resolution)
        if truth.clearance([p], cap_m=r + ROUTE_MARGIN_M + 0.1)[0] >= r + ROUTE_MARGIN_M:
            return p
    return None


def _wander_route(rng, truth, start, r, leg_m=(2.0, 8.0), n=ROUTE_POINTS):
    """``start`` and up to n - 1 further points, each reached from the last by a straight leg of ``leg_m``
    metres clear of walls."""
    route = [tuple(start)]
    for _ in range(n - 1):
        for _try in range(30):
            L, th = float(rng.uniform(*leg_m)), float(rng.uniform(-math.pi, math.pi))
            q = (route[-1][0] + L * math.cos(th), route[-1][1] + L * math.sin(th))
            if truth.clearance([q], cap_m=r + 1.0)[0] >= r + ROUTE_MARGIN_M and _segment_clear(truth, route[-1], q, r):
                route.append(q)
                break
    return tuple(route)


def _place_agents(rng, truth, count, keep_xy, make):
    """Up to ``count`` agents from ``make(rng, start, radius)``, their starts at random free points away from
    ``keep_xy`` and from each other."""
    agents = []
    for _ in range(count):
        for _try in range(50):
            r = float(rng.uniform(*PERSON_RADIUS_M))
            p = _random_point(rng, truth, r)
            if p is None or any(math.dist(p, k) < AGENT_KEEP_AWAY_M + r for k in keep_xy):
                continue
            if any(math.dist(p, a.route[0]) < r + a.radius_m + AGENT_START_GAP_M for a in agents):
                continue
            ag = make(rng, p, r)
            if ag is not None:
                agents.append(ag)
                break
    return agents


def _wanderer(rng, truth, p, r, behaviour=WAYPOINTS, leg_m=(2.0, 8.0), pause_s=(0.0, 3.0)):
    route = _wander_route(rng, truth, p, r, leg_m)
    if len(route) < 2:
        return None
    legs = 2 * (len(route) - 1)  # there and back
    return Agent(route, r, tuple(float(v) for v in rng.uniform(0.3, 1.2, legs)),
                 tuple(float(v) for v in rng.uniform(*pause_s, legs)), behaviour)


def _truth(grid, cells) -> LocalMap:
    blocked = grid.blocked.copy()
    if len(cells):
        blocked[cells[:, 1], cells[:, 0]] = True
    return LocalMap(grid.replace(blocked=blocked))


def _wanderers(rng, seed, grid, v_max) -> SimScenario:
    grid, a, b = _bundled_start_goal(rng, grid)
    path = _first_path(grid, a, b)
    n_static = int(rng.integers(0, 4))
    unknown = _place_static(grid, path, np.sort(rng.uniform(0.2, 0.85, n_static)), a, b, STATIC_KEEP_AWAY_M)
    truth = _truth(grid, unknown)
    start, goal = grid.cell_to_world(*a), grid.cell_to_world(*b)
    agents = _place_agents(rng, truth, int(rng.integers(2, 6)), [start, goal],
                           lambda g, p, r: _wanderer(g, truth, p, r))
    return SimScenario(f"wanderers-{seed}", grid, (*start, float(rng.uniform(-math.pi, math.pi))), goal, unknown,
                       tuple(agents), max_time_s=_time_limit(path, v_max), seed=seed)


def _static(rng, seed, grid, v_max) -> SimScenario:
    grid, a, b = _bundled_start_goal(rng, grid)
    path = _first_path(grid, a, b)
    singles = _place_static(grid, path, np.sort(rng.uniform(0.2, 0.85, int(rng.integers(1, 4)))), a, b,
                            STATIC_KEEP_AWAY_M)
    blocked = grid.blocked.copy()
    blocked[singles[:, 1], singles[:, 0]] = True
    cells = [tuple(c) for c in singles]
    sx, sy = grid.cell_to_world(*a)
    gx, gy = grid.cell_to_world(*b)
    s = arc_lengths(path)
    for _ in range(int(rng.integers(1, 4))):  # boxes of several cells, on the path or beside it
        w, h = int(rng.integers(1, 4)), int(rng.integers(2, 4))
        if rng.random() < 0.5:
            w, h = h, w
        i = min(len(s) - 2, int(np.searchsorted(s, float(rng.uniform(0.2, 0.85)) * s[-1])))
        d = path[i + 1] - path[i]
        nrm = np.array([-d[1], d[0]]) / (np.hypot(*d) or 1.0)
        off = float(rng.choice([0.0, 0.0, -1.5, 1.5])) * grid.resolution * max(w, h)
        cx, cy = grid.world_to_cell(*(path[i] + off * nrm))
        box = [(x, y) for x in range(cx - w // 2, cx - w // 2 + w) for y in range(cy - h // 2, cy - h // 2 + h)]
        box = [c for c in box if grid.in_bounds(*c) and not blocked[c[1], c[0]]]
        if not box or any(min(math.dist(grid.cell_to_world(*c), (sx, sy)), math.dist(grid.cell_to_world(*c), (gx, gy)))
                          < STATIC_KEEP_AWAY_M for c in box):
            continue
        for x, y in box:
            blocked[y, x] = True
        if _reachable(grid, blocked, a, b):
            cells += box
        else:
            for x, y in box:
                blocked[y, x] = False
    unknown = np.array(cells, dtype=np.int64).reshape(-1, 2)
    return SimScenario(f"static-{seed}", grid, (sx, sy, float(rng.uniform(-math.pi, math.pi))), (gx, gy), unknown,
                       (), max_time_s=_time_limit(path, v_max), seed=seed)


def _raster(width_m, height_m, free_rects, name) -> GridMap:
    """A map of GENERATED_RES_M cells, blocked except inside ``free_rects`` ((x0, y0, x1, y1) world metres,
    the map's lower-left corner at the origin)."""
    res = GENERATED_RES_M
    W, H = int(round(width_m / res)), int(round(height_m / res))
    x = (np.arange(W) + 0.5) * res
    y = (H - np.arange(H) - 0.5) * res
    X, Y = np.meshgrid(x, y)
    free = np.zeros((H, W), bool)
    for x0, y0, x1, y1 in free_rects:
        free |= (X >= x0) & (X <= x1) & (Y >= y0) & (Y <= y1)
    return GridMap(~free, resolution=res, name=name)


def _lane_agent(route, r, speed, pauses=(0.0,)):
    return Agent(tuple((float(x), float(y)) for x, y in route), r, (float(speed),), tuple(pauses), WAYPOINTS)


def _corridor(rng, seed, grid, v_max) -> SimScenario:
    """A corridor along x with side branches; agents keep to lanes one side of its middle."""
    length, width = float(rng.uniform(18.0, 28.0)), float(rng.uniform(1.5, 2.5))
    branch_len = float(rng.uniform(2.0, 4.0))
    y0 = WALL_M + branch_len
    rects = [(WALL_M, y0, WALL_M + length, y0 + width)]
    for _ in range(int(rng.integers(1, 4))):
        bx = float(rng.uniform(3.0, length - 3.0))
        bw = float(rng.uniform(1.2, 2.0))
        up = rng.random() < 0.5
        rects.append((WALL_M + bx, y0 + width if up else WALL_M, WALL_M + bx + bw,
                      y0 + width + branch_len if up else y0))
    grid = _raster(length + 2 * WALL_M, 2 * (WALL_M + branch_len) + width, rects, "corridor")
    mid = y0 + width / 2
    start, goal = (WALL_M + 1.0, mid), (WALL_M + length - 1.0, mid)
    agents = []

    def lane(r):
        side = 1.0 if rng.random() < 0.5 else -1.0
        return mid + side * (width / 2 - r - ROUTE_MARGIN_M - float(rng.uniform(0.0, 0.15)))

    def ok(p, r):
        return (min(math.dist(p, start), math.dist(p, goal)) >= AGENT_KEEP_AWAY_M + r
                and all(math.dist(p, a.route[0]) >= r + a.radius_m + AGENT_START_GAP_M for a in agents))

    left_end, right_end = WALL_M + ROUTE_MARGIN_M + 0.4, WALL_M + length - ROUTE_MARGIN_M - 0.4
    for _ in range(int(rng.integers(1, 4))):  # head-on: from ahead towards the start, then back
        r = float(rng.uniform(*PERSON_RADIUS_M))
        p = (float(rng.uniform(0.4, 0.95)) * length + WALL_M, lane(r))
        if ok(p, r):
            agents.append(_lane_agent([p, (left_end, p[1]), (right_end, p[1])], r, rng.uniform(0.5, 1.2)))
    for _ in range(int(rng.integers(1, 3))):  # overtaking: ahead, the robot's way, slower
        r = float(rng.uniform(*PERSON_RADIUS_M))
        p = (float(rng.uniform(0.15, 0.5)) * length + WALL_M, lane(r))
        if ok(p, r):
            agents.append(_lane_agent([p, (right_end, p[1]), (left_end, p[1])], r, rng.uniform(0.3, 0.6)))
    path = _first_path(grid, grid.world_to_cell(*start), grid.world_to_cell(*goal))
    return SimScenario(f"corridor-{seed}", grid, (*start, 0.0), goal, np.empty((0, 2), np.int64), tuple(agents),
                       max_time_s=_time_limit(path, v_max), seed=seed)


def _doorway(rng, seed, grid, v_max) -> SimScenario:
    """A room split by a wall across x with one or two doorways; people stop in a doorway 2-5 s."""
    W, H = float(rng.uniform(12.0, 18.0)), float(rng.uniform(8.0, 12.0))
    wall_x = WALL_M + W / 2
    n_doors = int(rng.integers(1, 3))
    doors = []
    for _ in range(50):
        if len(doors) == n_doors:
            break
        width, y = float(rng.uniform(1.0, 1.6)), float(rng.uniform(1.5, H - 1.5))
        if all(abs(y - yd) > (width + wd) / 2 + 1.0 for yd, wd in doors):
            doors.append((WALL_M + y, width))
    rects = [(WALL_M, WALL_M, wall_x - WALL_M / 2, WALL_M + H), (wall_x + WALL_M / 2, WALL_M, WALL_M + W, WALL_M + H)]
    rects += [(wall_x - WALL_M, yd - wd / 2, wall_x + WALL_M, yd + wd / 2) for yd, wd in doors]
    grid = _raster(W + 2 * WALL_M, H + 2 * WALL_M, rects, "doorway")
    truth = LocalMap(grid)

    def side_point(left, r):
        for _try in range(100):
            lo, hi = (WALL_M + 1.0, wall_x - 1.5) if left else (wall_x + 1.5, WALL_M + W - 1.0)
            x = float(rng.uniform(lo, hi))
            p = (x, float(rng.uniform(WALL_M + 1.0, WALL_M + H - 1.0)))
            if truth.clearance([p], cap_m=2.0)[0] >= r + ROUTE_MARGIN_M:
                return p
        return None

    start, goal = side_point(True, 0.5), side_point(False, 0.5)
    agents = []
    for _ in range(int(rng.integers(2, 5))):
        for _try in range(20):
            r = float(rng.uniform(*PERSON_RADIUS_M))
            yd, _wd = doors[int(rng.integers(len(doors)))]
            # straight through the doorway: a point before it, the doorway, a point after it
            route = [side_point(True, r), (wall_x - DOOR_APPROACH_M, yd), (wall_x, yd),
                     (wall_x + DOOR_APPROACH_M, yd), side_point(False, r)]
            if route[0] is None or route[-1] is None or \
                    not all(_segment_clear(truth, p, q, r) for p, q in zip(route, route[1:], strict=False)):
                continue
            if rng.random() < 0.5:
                route.reverse()
            a = route[0]
            if min(math.dist(a, start), math.dist(a, goal)) < AGENT_KEEP_AWAY_M + r or \
                    any(math.dist(a, o.route[0]) < r + o.radius_m + AGENT_START_GAP_M for o in agents):
                continue
            # pauses on arrival, leg by leg there and back: the doorway's are the stops
            stop = [float(v) for v in rng.uniform(2.0, 5.0, 2)]
            end = [float(v) for v in rng.uniform(0.0, 2.0, 2)]
            pauses = (0.0, stop[0], 0.0, end[0], 0.0, stop[1], 0.0, end[1])
            agents.append(Agent(tuple(route), r, tuple(float(v) for v in rng.uniform(0.5, 1.2, 8)), pauses,
                                WAYPOINTS))
            break
    path = _first_path(grid, grid.world_to_cell(*start), grid.world_to_cell(*goal))
    return SimScenario(f"doorway-{seed}", grid, (*start, _start_yaw(path)), goal, np.empty((0, 2), np.int64),
                       tuple(agents), max_time_s=_time_limit(path, v_max), seed=seed)


def _crowd(rng, seed, grid, v_max) -> SimScenario:
    """A hall with a few pillars; reactive agents going from goal to goal."""
    W, H = float(rng.uniform(12.0, 16.0)), float(rng.uniform(10.0, 14.0))
    grid = _raster(W + 2 * WALL_M, H + 2 * WALL_M, [(WALL_M, WALL_M, WALL_M + W, WALL_M + H)], "hall")
    blocked = grid.blocked.copy()
    for _ in range(int(rng.integers(0, 5))):  # pillars
        s = float(rng.uniform(0.4, 1.0))
        cx, cy = float(rng.uniform(3.0, W - 3.0)) + WALL_M, float(rng.uniform(3.0, H - 3.0)) + WALL_M
        x0, y1 = grid.world_to_cell(cx - s / 2, cy - s / 2)
        x1, y0 = grid.world_to_cell(cx + s / 2, cy + s / 2)
        blocked[y0:y1 + 1, x0:x1 + 1] = True
    grid = grid.replace(blocked=blocked)
    truth = LocalMap(grid)
    # start and goal near opposite walls
    if rng.random() < 0.5:
        start = (WALL_M + 1.0, float(rng.uniform(1.0, H - 1.0)) + WALL_M)
        goal = (WALL_M + W - 1.0, float(rng.uniform(1.0, H - 1.0)) + WALL_M)
    else:
        start = (float(rng.uniform(1.0, W - 1.0)) + WALL_M, WALL_M + 1.0)
        goal = (float(rng.uniform(1.0, W - 1.0)) + WALL_M, WALL_M + H - 1.0)
    if rng.random() < 0.5:
        start, goal = goal, start
    agents = _place_agents(rng, truth, int(rng.integers(4, 9)), [start, goal],
                           lambda g, p, r: _wanderer(g, truth, p, r, REACTIVE, (3.0, 10.0), (0.0, 1.0)))
    sc, gc = grid.world_to_cell(*start), grid.world_to_cell(*goal)
    path = _first_path(grid, sc, gc)
    return SimScenario(f"crowd-{seed}", grid, (*start, _start_yaw(path)), goal, np.empty((0, 2), np.int64),
                       tuple(agents), max_time_s=_time_limit(path, v_max), seed=seed)


_BUILDERS = {"shuttles": _shuttles, "wanderers": _wanderers, "crowd": _crowd, "corridor": _corridor,
             "doorway": _doorway, "static": _static}
#: the scenario families (see the module doc).
FAMILIES = tuple(_BUILDERS)
#: families that make their own map (a given grid is refused).
OWN_MAP = ("crowd", "corridor", "doorway")


def solvable(sc: SimScenario, robot=None, params=None) -> float | None:
    """The omniscient robot's arrival time on ``sc`` (:func:`~ibjps.sim.oracle.earliest_arrival`), s, or None."""
    robot = robot or FourWheelDiffDrive()
    params = params or DWAParams()
    return earliest_arrival(sc.world(), sc.start_pose[:2], sc.goal_xy, radius_m=robot.outer_radius_m,
                            v_max=robot.max_vel_x, max_time_s=sc.max_time_s,
                            goal_tolerance_m=params.xy_goal_tolerance)


def scenario_family(family: str, seed: int, grid: GridMap | None = None, v_max: float = 1.5) -> SimScenario:
    """The solvable scenario ``seed`` of ``family`` (see the module doc), on ``grid`` for the families that
    use bundled maps (a bundled map chosen by the seed without it)."""
    if family not in _BUILDERS:
        raise ValueError(f"unknown scenario family {family!r}; valid: {', '.join(FAMILIES)}")
    if grid is not None and family in OWN_MAP:
        raise ValueError(f"the {family} family brings its own map; with MAP use shuttles, wanderers or static")
    for attempt in range(MAX_DRAWS):
        # the first draw of shuttles is random_scenario(seed) itself
        rng = np.random.default_rng(seed if attempt == 0 else [seed, attempt])
        try:
            sc = _BUILDERS[family](rng, seed, grid, v_max)
        except ValueError:
            continue  # (no path between the drawn start and goal: draw again)
        sc = dataclasses.replace(sc, name=f"{family}-{seed}", family=family, redraws=attempt)
        arrival = solvable(sc)
        if arrival is not None:
            return dataclasses.replace(sc, oracle_time_s=arrival)
    raise ValueError(f"no solvable {family} scenario in {MAX_DRAWS} draws for seed {seed}")


SCENARIOS = {"paper30": paper30}


def scenario(name: str, grid: GridMap | None = None, v_max: float = 1.5) -> SimScenario:
    """A named scenario: ``paper30`` (on its own map), or ``FAMILY-SEED`` (e.g. ``crowd-7``; ``random-SEED`` is
    ``shuttles-SEED``), on ``grid`` if given and the family takes one."""
    if name in SCENARIOS:
        return SCENARIOS[name](v_max=v_max)
    family, _, num = name.rpartition("-")
    family = "shuttles" if family == "random" else family
    if family in _BUILDERS and num.isdigit():
        return scenario_family(family, int(num), grid, v_max=v_max)
    raise ValueError(f"unknown scenario {name!r}; valid: {', '.join(SCENARIOS)} or FAMILY-SEED with FAMILY one of "
                     f"{', '.join(FAMILIES)} or random (e.g. crowd-7, random-7)")
