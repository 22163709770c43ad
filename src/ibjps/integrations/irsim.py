"""Drive an IR-SIM world's differential robot with :class:`ibjps.local.Navigator`.

IR-SIM (``pip install 'ibjps[irsim]'``, i.e. ``ir-sim==2.12.0`` and ``pyrvo==0.4.3``) simulates the world, the
robot and its ``lidar2d``; ibjps plans and decides. At every IR-SIM step (the world's ``step_time`` is the
controller period) the robot's scan becomes ``(origin, end, hit)`` in world metres, the navigator gets the pose
and the velocity IR-SIM applied, and its ``(v, w)`` goes back through ``env.step([v, w])``::

    from ibjps.integrations.irsim import run_world
    run = run_world("hall_wander")            # a bundled world (see worlds()) or a path to a YAML file
    print(run.outcome, run.summary())

What the robot is told about (the known map):

* the world's grid map (``world: obstacle_map``), and
* every *static* obstacle, rasterised at ``resolution`` (0.1 m by default; a cell is blocked when the obstacle
  overlaps its inside),
* except the obstacles marked *unknown*: those named (IR-SIM ``name``, or ``group_name`` for a whole group)
  in the ``unknown=`` argument or in the file's ``ibjps: {unknown: [...]}`` block. IR-SIM reads only the
  ``irsim:`` block of a file that has one, so that block sits beside it::

      irsim:
        world: {...}
        robot: [...]
        obstacle: [{name: box_a, shape: ..., state: ...}, ...]
      ibjps:
        unknown: [box_a]

* An obstacle with a behaviour (``behavior`` or ``group_behavior``, e.g. ``rvo`` or ``dash``) moves: it is never
  on the map, the laser and the tracker find it. An ``unobstructed`` obstacle is neither seen by IR-SIM's
  laser nor stops the robot, so it is left out as well.

The robot's geometry and limits come from IR-SIM's robot (circle ``radius`` or rectangle ``length`` x
``width``, ``vel_max``, ``vel_min``, ``acce``); a ``params`` file or mapping (the names of
``ibjps/local/default_params.yaml``) overrides any of them. The goal is the robot's ``goal`` in the YAML
unless one is given.
"""

from __future__ import annotations

import contextlib
import errno
import io
import json
import math
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import yaml
from PIL import Image

from ibjps.grid.gridmap import GridMap
from ibjps.local.navigator import Navigator
from ibjps.local.params import DWAParams, config_from_dict
from ibjps.local.robot import FourWheelDiffDrive
from ibjps.sim.runner import ABORTED, AT_FAULT_MPS, COLLISION, REACHED, TIMEOUT, command_outcome

# Imported on first use (lazy): irsim and shapely, the optional ``irsim`` extra (a clear error without it, and
# ``import ibjps.integrations.irsim`` works without it), and matplotlib, needed only for the --gif animation.

#: cell size of the known map rasterised from the world's obstacles, metres.
DEFAULT_RESOLUTION_M = 0.1
#: IR-SIM grid maps hold 0..100; a cell above this is an obstacle (IR-SIM's own rule).
GRID_OCCUPIED_ABOVE = 50.0
#: a range within this fraction of ``range_max`` is IR-SIM's "no return" (it clips misses to range_max).
RANGE_MAX_TOLERANCE = 1e-6
#: acceleration used for IR-SIM's default unbounded ``acce`` (the DWA needs a finite window), m/s^2 / rad/s^2.
UNBOUNDED_ACC = 20.0
#: speed towards an obstacle above which a collision with a moving one is the robot's fault, m/s
#: (the rule of :mod:`ibjps.sim.runner`).
FAULT_APPROACH_SPEED_MS = AT_FAULT_MPS
#: a run's default time limit: this much plus ``TIME_LIMIT_PER_M_S`` per metre of straight line to the goal
#: at the robot's top speed (detours, doors and waiting for people take time).
TIME_LIMIT_BASE_S = 30.0
TIME_LIMIT_PER_M_S = 4.0
#: frames per second of the --gif animation and the most frames it holds.
GIF_FPS = 10
GIF_MAX_FRAMES = 400

WORLDS_DIR = Path(__file__).with_name("irsim_worlds")


def _irsim():
    """The ``irsim`` module, imported on first use; a clear message when it is not installed."""
    try:
        import matplotlib
    except ImportError:  # pragma: no cover - matplotlib is a dependency of ibjps
        matplotlib = None
    backend = matplotlib.get_backend() if matplotlib is not None else None
    try:
        # IR-SIM picks an interactive matplotlib backend at import and prints each it fails to load; keep
        # stdout clean (--json) and give the process its backend back (ibjps draws off-screen anyway)
        with contextlib.redirect_stdout(io.StringIO()):
            import irsim
    except ImportError as exc:
        raise ImportError("ibjps.integrations.irsim needs IR-SIM: pip install 'ibjps[irsim]' "
                          "(ir-sim==2.12.0 and pyrvo==0.4.3)") from exc
    finally:
        if backend is not None:
            with contextlib.suppress(Exception):
                matplotlib.use(backend)
    return irsim


# ---------------------------------------------------------------------------------------------- worlds
def worlds() -> dict[str, Path]:
    """The bundled IR-SIM worlds, name -> YAML file."""
    return {p.stem: p for p in sorted(WORLDS_DIR.glob("*.yaml"))}


def resolve_world(world_yaml) -> Path:
    """A bundled world's name or a YAML path -> an existing file, else a ValueError saying what exists."""
    path = Path(world_yaml)
    if path.is_file():
        return path
    bundled = worlds()
    if str(world_yaml) in bundled:
        return bundled[str(world_yaml)]
    raise ValueError(f"IR-SIM world {str(world_yaml)!r} not found: neither a file nor a bundled world "
                     f"({', '.join(bundled)})")


def _read_yaml(path: Path) -> dict:
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({exc})") from None
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: an IR-SIM world is a mapping with world / robot / obstacle blocks")
    return doc


def _unknown_from_file(doc: dict, path: Path) -> list[str]:
    block = doc.get("ibjps") if isinstance(doc.get("irsim"), dict) else None
    if block is None:
        return []
    names = block.get("unknown", []) if isinstance(block, dict) else None
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ValueError(f"{path}: 'ibjps: unknown' must be a list of obstacle names")
    return names


# ---------------------------------------------------------------------------------------------- scan
def scan_to_points(scan: dict, pose, lidar_offset=(0.0, 0.0, 0.0)):
    """An IR-SIM ``lidar2d`` scan (``env.get_lidar_scan()``) as ``(origin (1, 2), end (N, 2), hit (N,))`` in
    world metres.

    Beam i points at ``yaw + offset_yaw + angle_min + i * angle_increment`` from the sensor, which sits at the
    ``lidar_offset`` (x, y, yaw in the robot's frame) from ``pose`` = (x, y, yaw). A range at ``range_max`` (IR-SIM
    clips misses to it) or a non-finite one is no hit; its end point is at ``range_max``.
    """
    ranges = np.asarray(scan["ranges"], dtype=float).ravel()
    range_max = float(scan["range_max"])
    angles = float(scan["angle_min"]) + np.arange(ranges.size) * float(scan["angle_increment"])
    x, y, yaw = (float(c) for c in pose[:3])
    off = [float(c) for c in lidar_offset]
    ox, oy, oyaw = (off + [0.0, 0.0, 0.0])[:3]
    c, s = math.cos(yaw), math.sin(yaw)
    sx, sy = x + c * ox - s * oy, y + s * ox + c * oy
    finite = np.isfinite(ranges)
    hit = finite & (ranges < range_max * (1.0 - RANGE_MAX_TOLERANCE))
    r = np.where(hit, ranges, range_max)
    a = yaw + oyaw + angles
    end = np.column_stack([sx + r * np.cos(a), sy + r * np.sin(a)])
    return np.array([[sx, sy]]), end, hit


# ---------------------------------------------------------------------------------------------- the map
def rasterise(geometries, width_m: float, height_m: float, offset_xy=(0.0, 0.0),
              resolution: float = DEFAULT_RESOLUTION_M, name: str = "") -> GridMap:
    """A :class:`GridMap` of the rectangle ``offset_xy`` .. ``offset_xy + (width_m, height_m)`` with every cell
    blocked that a shapely geometry of ``geometries`` overlaps: an area must cover part of the cell's inside
    (a wall face on a cell border does not block the free cell beside it); a line blocks every cell it
    touches (it has no inside)."""
    import shapely

    res = float(resolution)
    if not (math.isfinite(res) and res > 0):
        raise ValueError(f"map resolution must be a positive number of metres, got {resolution!r}")
    ox, oy = (float(v) for v in offset_xy)
    w, h = max(1, round(width_m / res)), max(1, round(height_m / res))
    blocked = np.zeros((h, w), dtype=bool)
    for geom in geometries:
        if geom is None or geom.is_empty:
            continue
        x0, y0, x1, y1 = geom.bounds
        i0, i1 = max(0, math.floor((x0 - ox) / res)), min(w - 1, math.floor((x1 - ox) / res))
        j0, j1 = max(0, math.floor((y0 - oy) / res)), min(h - 1, math.floor((y1 - oy) / res))
        if i0 > i1 or j0 > j1:
            continue
        ii, jj = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1), indexing="ij")
        boxes = shapely.box(ox + ii * res, oy + jj * res, ox + (ii + 1) * res, oy + (jj + 1) * res)
        shapely.prepare(geom)
        over = shapely.intersects(geom, boxes)
        if geom.area > 0:
            over &= ~shapely.touches(geom, boxes)
        # j counts cells up from the bottom; GridMap row 0 is the top row
        blocked[h - 1 - jj[over], ii[over]] = True
    return GridMap(blocked, res, (ox, oy, 0.0), name=name)


@dataclass(frozen=True)
class ObstacleSplit:
    """Which IR-SIM obstacles the robot is told about (names as IR-SIM gives them)."""

    known: tuple[str, ...]
    unknown: tuple[str, ...]
    moving: tuple[str, ...]
    #: ``unobstructed`` ones: passed through and not seen, so neither on the map nor checked.
    ignored: tuple[str, ...]


def _is_moving(obj) -> bool:
    return bool(obj.beh_config)


def split_obstacles(env, unknown=()) -> tuple[ObstacleSplit, dict]:
    """Sort ``env.obstacle_list`` into known static, unknown static, moving and ignored (see the module
    docstring); also returns name -> object. Names in ``unknown`` that match no obstacle are an error."""
    unknown = set(unknown or ())
    known, hidden, moving, ignored, by_name = [], [], [], [], {}
    matched = set()
    for obj in env.obstacle_list:
        if obj.shape == "map":  # the grid map, handled as a grid
            continue
        by_name[obj.name] = obj
        tags = {obj.name, obj.group_name} & unknown
        matched |= tags
        if obj.unobstructed:
            ignored.append(obj.name)
        elif _is_moving(obj):
            moving.append(obj.name)
        elif tags:
            hidden.append(obj.name)
        else:
            known.append(obj.name)
    missing = sorted(unknown - matched)
    if missing:
        names = ", ".join(sorted(by_name)) or "none"
        raise ValueError(f"unknown obstacle(s) {', '.join(missing)} are not in the world (its obstacles: {names})")
    return ObstacleSplit(tuple(known), tuple(hidden), tuple(moving), tuple(ignored)), by_name


def known_map(env, resolution: float = DEFAULT_RESOLUTION_M, unknown=(), name: str = "") -> GridMap:
    """The map the robot is told about: the world's grid map plus its known static obstacles (see the module
    docstring), at ``resolution`` metres per cell (a grid map's own cell size when it has square cells)."""
    split, by_name = split_obstacles(env, unknown)
    with warnings.catch_warnings():  # IR-SIM warns when the grid's cell size differs from the request
        warnings.simplefilter("ignore")
        m = env.get_map(resolution)
    grid = m.grid
    res = float(resolution)
    if grid is not None:
        rx, ry = m.grid_resolution
        if math.isclose(rx, ry, rel_tol=1e-6):
            res = float(rx)
    out = rasterise([by_name[n].geometry for n in split.known], m.width, m.height, m.world_offset, res, name)
    if grid is None:
        return out
    # sample IR-SIM's grid (x index first, y up) at our cell centres
    rx, ry = m.grid_resolution
    cx, cy = out.cell_to_world(*np.meshgrid(np.arange(out.width), np.arange(out.height)))
    gi = np.clip(((cx - m.world_offset[0]) / rx).astype(int), 0, grid.shape[0] - 1)
    gj = np.clip(((cy - m.world_offset[1]) / ry).astype(int), 0, grid.shape[1] - 1)
    return out.replace(blocked=out.blocked | (grid[gi, gj] > GRID_OCCUPIED_ABOVE))


# ---------------------------------------------------------------------------------------------- the robot
def robot_from_irsim(robot_obj, step_time: float, overrides=None) -> tuple[FourWheelDiffDrive, DWAParams]:
    """Our robot model and DWA parameters for an IR-SIM diff robot: its circle radius (or rectangle
    footprint), ``vel_max`` / ``vel_min`` and ``acce``; the controller runs at the world's step rate.
    ``overrides`` (a mapping of ``default_params.yaml`` names) wins over all of these."""
    vmax = [float(v) for v in np.ravel(robot_obj.vel_max)]
    vmin = [float(v) for v in np.ravel(robot_obj.vel_min)]
    acce = [float(a) for a in np.ravel(robot_obj.info.acce)]
    acce = [a if math.isfinite(a) and a > 0 else UNBOUNDED_ACC for a in acce]
    doc: dict = {"max_vel_x": vmax[0], "max_vel_theta": vmax[1], "acc_lim_x": acce[0], "acc_lim_theta": acce[1],
                 "controller_frequency": 1.0 / float(step_time)}
    if vmin[0] > 0:
        doc["min_vel_x"] = vmin[0]
    if vmin[0] < 0:  # the back-off recovery may reverse only as far as IR-SIM lets it
        doc["escape_vel"] = max(vmin[0], FourWheelDiffDrive.escape_vel)
    if robot_obj.shape == "rectangle":
        x0, y0, x1, y1 = robot_obj.original_geometry.bounds  # in the body frame
        length, width = float(x1 - x0), float(y1 - y0)
        doc.update(footprint_m=[length, width], robot_radius=math.hypot(length, width) / 2)
        half = width / 2
    else:
        radius = float(robot_obj.radius)
        doc["robot_radius"] = radius
        half = radius / 2
    # IR-SIM's diff drive has no wheel limit: the wheels sit inside the body and never bind before vel_max
    doc.update(half_wheelbase_m=half, half_track_m=half)
    doc["max_wheel_vel"] = vmax[0] + vmax[1] * 2 * half + 1e-6
    doc.update(dict(overrides or {}))
    return config_from_dict(doc, "IR-SIM robot and --params")


def _overrides(params) -> dict:
    """``params`` (None, a mapping, or a YAML file of parameter names) as a flat mapping."""
    if params is None:
        return {}
    if isinstance(params, dict):
        return dict(params)
    path = Path(params)
    if not path.is_file():
        raise ValueError(f"--params {path}: no such file")
    doc = _read_yaml(path) if path.read_text(encoding="utf-8").strip() else {}
    flat = {}
    for key, value in doc.items():  # the robot: / dwa: sub-mappings load_config accepts
        if key in ("robot", "dwa") and isinstance(value, dict):
            flat.update(value)
        else:
            flat[key] = value
    return flat


# ---------------------------------------------------------------------------------------------- a run
@dataclass(frozen=True, eq=False)
class IrsimRun:
    """One IR-SIM run driven by the navigator. Arrays are per control step; units s, m, rad, m/s, rad/s."""

    world: str
    outcome: str
    time_to_goal_s: float | None
    #: smallest distance between the robot's and any obstacle's geometry over the run (0 in a collision).
    min_clearance_m: float
    #: "static" or "moving" for a collision, else "".
    collision_with: str
    #: IR-SIM names of what the robot touched.
    collided_objects: tuple[str, ...]
    #: a static obstacle, or a moving one the robot was driving towards; None when not a collision.
    robot_at_fault: bool | None
    travelled_m: float
    steps: int
    reason: str
    start: tuple[float, float, float]
    goal: tuple[float, float]
    seed: int
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    y: np.ndarray = field(repr=False)
    yaw: np.ndarray = field(repr=False)
    #: the velocity IR-SIM applied at each step.
    v: np.ndarray = field(repr=False)
    w: np.ndarray = field(repr=False)
    split: ObstacleSplit | None = field(default=None, repr=False)

    @property
    def success(self) -> bool:
        return self.outcome == REACHED

    def summary(self) -> dict:
        """The scalar figures as a JSON-friendly dict."""
        return {"world": self.world, "seed": self.seed, "outcome": self.outcome, "success": self.success,
                "time_to_goal_s": None if self.time_to_goal_s is None else round(self.time_to_goal_s, 3),
                "min_clearance_m": round(self.min_clearance_m, 4) if math.isfinite(self.min_clearance_m) else None,
                "collision_with": self.collision_with, "collided_objects": list(self.collided_objects),
                "robot_at_fault": self.robot_at_fault, "travelled_m": round(self.travelled_m, 3),
                "steps": self.steps, "duration_s": round(float(self.t[-1]), 3) if len(self.t) else 0.0,
                "reason": self.reason, "start": [round(c, 3) for c in self.start],
                "goal": [round(c, 3) for c in self.goal],
                "obstacles": None if self.split is None else {k: list(v) for k, v in asdict(self.split).items()}}


def _make_env(path: Path, seed: int):
    irsim = _irsim()
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            return irsim.make(str(path), headless=True, seed=seed, log_level="ERROR")
        except (KeyError, ValueError, TypeError, FileNotFoundError) as exc:
            raise ValueError(f"{path}: IR-SIM cannot load this world ({type(exc).__name__}: {exc})") from None


def _check_robot(env, path: Path):
    if not env.robot_list:
        raise ValueError(f"{path}: the world has no robot")
    robot = env.robot_list[0]
    if robot.kinematics != "diff":
        raise ValueError(f"{path}: the first robot has {robot.kinematics!r} kinematics; ibjps drives a "
                         f"differential ('diff') robot")
    if robot.lidar is None or robot.lidar.sensor_type != "lidar2d":
        raise ValueError(f"{path}: the robot has no 'lidar2d' sensor; the navigator needs its scan")
    return robot


def _pose(robot_obj) -> tuple[float, float, float]:
    s = np.ravel(robot_obj.state)
    return float(s[0]), float(s[1]), float(s[2])


def _velocity(robot_obj) -> tuple[float, float]:
    v = np.ravel(robot_obj.velocity)
    return float(v[0]), float(v[1])


def _at_fault(robot_obj, touched) -> bool:
    """The robot drove into what it touched: any static obstacle, or a moving one it was approaching (its
    speed towards the obstacle's centre above a small threshold)."""
    x, y, yaw = _pose(robot_obj)
    v, _ = _velocity(robot_obj)
    for obj in touched:
        if not _is_moving(obj):
            return True
        cx, cy = (float(c) for c in np.ravel(obj.state)[:2])
        d = math.hypot(cx - x, cy - y) or 1.0
        if v * (math.cos(yaw) * (cx - x) + math.sin(yaw) * (cy - y)) / d > FAULT_APPROACH_SPEED_MS:
            return True
    return False


class _Clearance:
    """Distance from the robot's geometry to the nearest obstacle (static ones in a tree built once)."""

    def __init__(self, env, split: ObstacleSplit, by_name: dict):
        import shapely

        self._shapely = shapely
        statics = [by_name[n].geometry for n in (*split.known, *split.unknown)]
        statics += [o.geometry for o in env.obstacle_list if o.shape == "map"]
        self._tree = shapely.STRtree(statics) if statics else None
        self._moving = [by_name[n] for n in split.moving]

    def __call__(self, robot_geom) -> float:
        best = math.inf
        if self._tree is not None:
            _, dist = self._tree.query_nearest(robot_geom, return_distance=True)
            if len(dist):
                best = float(np.min(dist))
        if self._moving:
            best = min(best, float(np.min(self._shapely.distance(robot_geom, [o.geometry for o in self._moving]))))
        return best


def run_world(world_yaml, *, seed: int = 0, goal=None, max_time_s: float | None = None, params=None,
              robot: FourWheelDiffDrive | None = None, gif=None, unknown=None,
              resolution: float = DEFAULT_RESOLUTION_M, overwrite: bool = False) -> IrsimRun:
    """Drive the first robot of an IR-SIM world to its goal with the navigator.

    ``world_yaml``: a YAML file or a bundled world's name (:func:`worlds`). ``seed``: IR-SIM's random generator
    (random obstacles, wandering goals). ``goal``: (x, y) world metres, else the robot's ``goal``.
    ``max_time_s``: time limit, else ``TIME_LIMIT_BASE_S + TIME_LIMIT_PER_M_S`` x the straight-line time.
    ``params``: a YAML file or mapping of ``default_params.yaml`` names over the robot's IR-SIM limits;
    ``robot``: our robot model to use instead of the one derived from IR-SIM. ``unknown``: names of static
    obstacles left off the map (added to the file's ``ibjps: unknown`` list). ``gif``: write an animation
    there (an existing file only with ``overwrite``). Bad input raises ValueError.
    """
    path = resolve_world(world_yaml)
    gif = Path(gif) if gif is not None else None
    if gif is not None and gif.exists() and not overwrite:
        raise FileExistsError(errno.EEXIST, "already exists (pass --overwrite to replace it)", str(gif))
    doc = _read_yaml(path)
    hidden = [*_unknown_from_file(doc, path), *(unknown or ())]
    env = _make_env(path, seed)
    try:
        robot_obj = _check_robot(env, path)
        split, by_name = split_obstacles(env, hidden)
        grid = known_map(env, resolution, hidden, name=path.stem)
        derived_robot, nav_params = robot_from_irsim(robot_obj, env.step_time, _overrides(params))
        robot = robot or derived_robot
        start = _pose(robot_obj)
        goal_xy = _goal(robot_obj, goal, path, grid, split, by_name)
        if max_time_s is None:
            straight = math.hypot(goal_xy[0] - start[0], goal_xy[1] - start[1])
            max_time_s = TIME_LIMIT_BASE_S + TIME_LIMIT_PER_M_S * straight / robot.max_vel_x
        if not (math.isfinite(max_time_s) and max_time_s > 0):
            raise ValueError(f"max_time_s must be a positive number of seconds, got {max_time_s!r}")
        nav = Navigator(grid, robot, nav_params)
        return _drive(env, robot_obj, nav, path, seed, start, goal_xy, float(max_time_s), split, by_name, grid, gif)
    finally:
        with contextlib.suppress(Exception), contextlib.redirect_stdout(io.StringIO()):
            env.end(0)


def _goal(robot_obj, goal, path: Path, grid: GridMap, split: ObstacleSplit, by_name: dict):
    import shapely

    if goal is None:
        g = robot_obj.goal
        if g is None:
            raise ValueError(f"{path}: the robot has no goal; give one (goal=(x, y))")
        goal = np.ravel(g)[:2]
    try:
        gx, gy = (float(c) for c in np.ravel(goal)[:2])
    except (TypeError, ValueError):
        raise ValueError(f"goal must be (x, y) in metres, got {goal!r}") from None
    if not (math.isfinite(gx) and math.isfinite(gy)):
        raise ValueError(f"goal must be finite, got ({gx}, {gy})")
    cell = grid.world_to_cell(gx, gy)
    if not grid.in_bounds(*cell):
        raise ValueError(f"the goal ({gx:g}, {gy:g}) m is outside the world {grid.bounds_m()}")
    point = shapely.Point(gx, gy)
    inside = [n for n in (*split.known, *split.unknown) if by_name[n].geometry.covers(point)]
    if inside or grid.blocked[cell[1], cell[0]]:
        what = f"obstacle {inside[0]}" if inside else "the grid map's obstacles"
        raise ValueError(f"the goal ({gx:g}, {gy:g}) m is inside {what}")
    return gx, gy


def _drive(env, robot_obj, nav, path, seed, start, goal_xy, max_time_s, split, by_name, grid, gif) -> IrsimRun:
    step_time = float(env.step_time)
    clearance = _Clearance(env, split, by_name)
    offset = env.get_lidar_offset()
    moving_objs = [by_name[n] for n in split.moving]
    frame_every = max(1, round(1.0 / (GIF_FPS * step_time)))
    frames = []  # (step, [moving geometries]) for the gif

    pose, vel = start, _velocity(robot_obj)
    rows = []
    outcome, reason, t_goal = TIMEOUT, f"not at the goal after {max_time_s:g} s", None
    hit_kind, touched_names, fault = "", (), None
    min_gap = clearance(robot_obj.geometry)
    travelled, steps, t = 0.0, 0, 0.0
    scan = scan_to_points(env.get_lidar_scan(), pose, offset)
    nav.observe(scan, t=t)  # what is in view at the start counts for the first plan, as in our simulator
    if not nav.set_goal(goal_xy, pose, t=t):
        outcome, reason = ABORTED, nav.reason
    while outcome == TIMEOUT and t < max_time_s - 1e-9:
        cmd = nav.step(pose, vel, scan=scan, t=t)
        rows.append((t, *pose, *vel))
        if gif is not None and steps % frame_every == 0:
            frames.append((len(rows) - 1, [o.geometry for o in moving_objs]))
        end = command_outcome(cmd, t)
        if end is not None:
            outcome, t_goal, reason = end
            break
        env.step([float(cmd.v), float(cmd.w)])
        steps += 1
        t = steps * step_time
        new = _pose(robot_obj)
        travelled += math.hypot(new[0] - pose[0], new[1] - pose[1])
        pose, vel = new, _velocity(robot_obj)
        min_gap = min(min_gap, clearance(robot_obj.geometry))
        if robot_obj.collision:
            touched = [o for o in robot_obj.collision_obj if not o.unobstructed] or list(robot_obj.collision_obj)
            touched_names = tuple(o.name for o in touched)
            hit_kind = "moving" if any(_is_moving(o) for o in touched) else "static"
            fault = _at_fault(robot_obj, touched)
            outcome, min_gap = COLLISION, 0.0
            reason = f"touched {', '.join(touched_names)} ({hit_kind}) at t = {t:.2f} s"
            break
        scan = scan_to_points(env.get_lidar_scan(), pose, offset)
    if outcome != REACHED:
        rows.append((t, *pose, *vel))
        if gif is not None:
            frames.append((len(rows) - 1, [o.geometry for o in moving_objs]))
    arr = np.array(rows, dtype=float).reshape(-1, 6)
    run = IrsimRun(world=path.stem, outcome=outcome, time_to_goal_s=t_goal, min_clearance_m=float(min_gap),
                   collision_with=hit_kind, collided_objects=touched_names, robot_at_fault=fault,
                   travelled_m=travelled, steps=steps, reason=reason, start=start, goal=tuple(goal_xy), seed=seed,
                   t=arr[:, 0], x=arr[:, 1], y=arr[:, 2], yaw=arr[:, 3], v=arr[:, 4], w=arr[:, 5], split=split)
    if gif is not None:
        statics = {n: by_name[n].geometry for n in (*split.known, *split.unknown)}
        _save_gif(run, grid, statics, set(split.unknown), frames, nav.robot.outer_radius_m, gif,
                  fps=max(1.0, 1.0 / (frame_every * step_time)))
    return run


# ---------------------------------------------------------------------------------------------- the gif
def _draw_geometry(ax, geom, **style):
    from matplotlib.patches import Polygon as MplPolygon

    parts = getattr(geom, "geoms", [geom])
    for g in parts:
        if g.geom_type == "Polygon":
            ax.add_patch(MplPolygon(np.asarray(g.exterior.coords), closed=True, **style))
        elif g.geom_type in ("LineString", "LinearRing"):
            xy = np.asarray(g.coords)
            ax.plot(xy[:, 0], xy[:, 1], color=style.get("facecolor", "k"), lw=2)
        elif hasattr(g, "geoms"):
            _draw_geometry(ax, g, **style)


def _save_gif(run: IrsimRun, grid: GridMap, statics: dict, unknown: set, frames, radius_m: float, out: Path,
              fps: float) -> Path:
    """An animation of the run drawn off-screen with matplotlib (no window): the known map, the unknown
    static obstacles, the moving ones, the robot and its trail."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    if len(frames) > GIF_MAX_FRAMES:
        keep = np.linspace(0, len(frames) - 1, GIF_MAX_FRAMES).round().astype(int)
        frames = [frames[k] for k in keep]
    xmin, ymin, xmax, ymax = grid.bounds_m()
    aspect = (ymax - ymin) / max(xmax - xmin, 1e-9)
    fig = Figure(figsize=(6.4, max(2.0, 6.4 * aspect) + 0.4), dpi=80)
    canvas = FigureCanvasAgg(fig)
    images = []
    for row, moving in frames:
        fig.clear()
        ax = fig.add_subplot(111)
        ax.imshow(grid.blocked, cmap="Greys", vmin=0, vmax=1.6, extent=(xmin, xmax, ymin, ymax),
                  interpolation="nearest")
        for name, geom in statics.items():
            if name in unknown:
                _draw_geometry(ax, geom, facecolor="tab:orange", edgecolor="none", alpha=0.8)
        for geom in moving:
            _draw_geometry(ax, geom, facecolor="tab:red", edgecolor="none", alpha=0.7)
        ax.plot(run.x[:row + 1], run.y[:row + 1], color="tab:blue", lw=1)
        ax.add_patch(Circle((run.x[row], run.y[row]), radius_m, color="tab:blue", alpha=0.8))
        ax.plot(*run.goal, marker="*", color="tab:green", ms=12)
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_aspect("equal")
        ax.set_title(f"{run.world}  t = {run.t[row]:.1f} s  {run.outcome if row == len(run.t) - 1 else ''}",
                     fontsize=9)
        canvas.draw()
        images.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3]).convert(
            "P", palette=Image.Palette.ADAPTIVE))
    out.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(out, save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
    return out


# ---------------------------------------------------------------------------------------------- the CLI
def main_simulate(args) -> int:
    """``ibjps simulate --irsim WORLD.yaml [--gif FILE] [--overwrite] [--seed S] [--params FILE] [--max-time S]
    [--json]``: one run; prints the outcome (JSON with --json); 0 when the goal was reached, 1 when not.
    Bad input exits with a one-line message (SystemExit), not a traceback."""
    world = getattr(args, "irsim", None)
    if not world:
        raise SystemExit("ibjps simulate --irsim: give an IR-SIM world YAML file (or a bundled world: "
                         f"{', '.join(worlds())})")
    try:
        run = run_world(world, seed=getattr(args, "seed", 0) or 0, params=getattr(args, "params", None),
                        max_time_s=getattr(args, "max_time", None), gif=getattr(args, "gif", None),
                        overwrite=bool(getattr(args, "overwrite", False)))
    except (ValueError, ImportError) as exc:
        raise SystemExit(f"ibjps simulate --irsim: {exc}") from None
    except FileExistsError as exc:
        raise SystemExit(f"ibjps simulate --irsim: {exc.filename}: {exc.strerror}") from None
    doc = run.summary()
    if getattr(args, "gif", None):
        doc["files"] = [str(args.gif)]
    if getattr(args, "json", False):
        print(json.dumps(doc, indent=2))
    else:
        print(f"IR-SIM world {run.world} (seed {run.seed}): {run.outcome}"
              + (f" in {run.time_to_goal_s:.1f} s" if run.time_to_goal_s is not None else ""))
        for key in ("travelled_m", "min_clearance_m", "steps", "collision_with", "robot_at_fault", "reason"):
            if doc[key] not in ("", None):
                print(f"  {key + ':':<17} {doc[key]}")
        for p in doc.get("files", []):
            print(f"  wrote {p}")
    return 0 if run.success else 1
