"""The ROS 1 navigation node: a drop-in for ``move_base`` driving a robot with I-BJPS + Bezier + DWA.

Started by ``ibjps ros [--params FILE]`` or ``python -m ibjps.ros1`` (node name ``move_base``). Interface
(names relative to the node's namespace; remap as usual, e.g. ``map:=/other_map``):

* subscribes ``map`` (nav_msgs/OccupancyGrid, latched: a new map replaces the old one and re-plans an active
  goal), ``odom`` (nav_msgs/Odometry: the robot pose and velocity), ``scan`` (sensor_msgs/LaserScan,
  optional: obstacles not on the map), ``move_base_simple/goal`` (geometry_msgs/PoseStamped, as RViz sends);
* offers ``~make_plan`` (nav_msgs/GetPlan) and the ``move_base`` action (move_base_msgs/MoveBaseAction);
* publishes ``~plan`` (nav_msgs/Path, latched) and ``cmd_vel`` (geometry_msgs/Twist) at
  ``controller_frequency``.

See ``docs/ros.md`` for parameters and semantics. The functions at module level import no ROS module (they
are unit-tested without ROS); :func:`run` imports rospy through :mod:`ibjps.ros._rospath`.
"""

from __future__ import annotations

import argparse
import math
import sys
import threading
import time
import traceback
from dataclasses import dataclass

import numpy as np
import yaml

from ibjps.grid.gridmap import GridMap
from ibjps.local import Navigator
from ibjps.local.params import GROUP_TITLES, config_from_dict, parameter_table
from ibjps.local.paramspec import ParamSpec, check_fields, param, specs
from ibjps.path.smooth import smooth
from ibjps.planner import Planner
from ibjps.ros._rospath import RosUnavailable, import_rospy
from ibjps.ros.occupancy import grid_from_msg, quaternion_from_yaw, yaw_from_quaternion

__all__ = ["NodeParams", "nearest_free_cell", "node_parameter_table", "plan_between", "ros2_parameter_descriptors",
           "ros_parameter_table", "run", "scan_to_world", "split_params"]


# --------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class NodeParams:
    """Parameters of the node itself (the planners' parameters are those of ``ibjps.local``'s YAML), declared
    like them (:func:`~ibjps.local.paramspec.param`; listed by :func:`node_parameter_table`)."""

    global_frame: str = param(
        "map", unit="",
        doc="frame of the map, of the published plan and of accepted goals (an empty frame_id counts as this one).")
    odom_frames: tuple[str, ...] = param(
        (), unit="",
        doc="frames whose Odometry poses are taken as poses in ``global_frame`` (e.g. ``[odom]`` where odom and map "
            "coincide, as in a simulator). Odometry in any other frame is logged and ignored (the node has no tf).")
    use_scan: bool = param(
        True, unit="",
        doc="subscribe ``scan`` and mark its hits as obstacles (the LaserScan must be in the robot's base frame, "
            "placed by ``laser_x``/``laser_y``/``laser_yaw``).")
    laser_x: float = param(0.0, unit="m", doc="x of the laser in the robot's base frame.")
    laser_y: float = param(0.0, unit="m", doc="y of the laser in the robot's base frame.")
    laser_yaw: float = param(0.0, unit="rad", doc="yaw of the laser in the robot's base frame.")
    occupied_thresh: float = param(
        0.65, unit="1", ge=0, le=1, constraint="> free_thresh",
        doc="OccupancyGrid cell rule: occupancy/100 >= occupied_thresh is occupied.")
    free_thresh: float = param(
        0.196, unit="1", ge=0, le=1, constraint="< occupied_thresh",
        doc="OccupancyGrid cell rule: occupancy/100 < free_thresh is free; between the two thresholds, unknown.")
    unknown: str = param(
        "blocked", unit="", choices=("blocked", "free"),
        doc='what unknown cells (-1, and values between the thresholds) become: "blocked" or "free".')
    odom_timeout: float = param(
        1.0, unit="s", gt=0,
        doc="an Odometry older than this is no pose: the robot brakes and a goal waits for a fresh one.")

    def __post_init__(self):
        check_fields(self, "node", to_float=True)  # each field against its param() declaration
        if not self.free_thresh < self.occupied_thresh:
            raise ValueError(f"node parameters need 0 <= free_thresh < occupied_thresh <= 1, got free_thresh "
                             f"{self.free_thresh!r} and occupied_thresh {self.occupied_thresh!r}")


#: group -> title of :func:`ros_parameter_table`'s rows, in its order
ROS_GROUP_TITLES = {**GROUP_TITLES, "node": "ROS node (NodeParams; ibjps ros only)"}


def node_parameter_table() -> list[ParamSpec]:
    """The node's own parameters (group ``node``) as :class:`~ibjps.local.paramspec.ParamSpec` rows."""
    return specs(NodeParams, "node")


def ros_parameter_table() -> list[ParamSpec]:
    """Every parameter the node accepts: the planners' (``robot``, ``dwa``:
    :func:`ibjps.local.params.parameter_table`), then its own (``node``)."""
    return [*parameter_table(), *node_parameter_table()]


def ros2_parameter_descriptors() -> list[dict]:
    """Every parameter the node accepts as plain ``rcl_interfaces/msg/ParameterDescriptor`` data (name,
    type, description with unit, range; see :meth:`~ibjps.local.paramspec.ParamSpec.ros2_descriptor`),
    for a ROS 2 node to declare; imports no ROS module."""
    return [spec.ros2_descriptor() for spec in ros_parameter_table()]


NODE_KEYS = frozenset(spec.name for spec in node_parameter_table())


def split_params(doc: dict | None, source: str = "parameters"):
    """``(NodeParams, robot, dwa_params)`` from one flat mapping: the node's own keys (those of
    :func:`node_parameter_table`; a single name where a list of names is declared counts as that list), and
    the planners' keys (``ibjps.local.config_from_dict``: an unknown name is an error). Raises
    ``ValueError``."""
    doc = dict(doc or {})
    node_kw = {k: doc.pop(k) for k in list(doc) if k in NODE_KEYS}
    try:
        node = NodeParams(**node_kw)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: {exc}") from None
    robot, params = config_from_dict(doc, source)
    return node, robot, params


# --------------------------------------------------------------------------- pure helpers
def nearest_free_cell(grid: GridMap, wx: float, wy: float, tolerance_m: float = 0.0, labels=None,
                      label: int | None = None):
    """The free cell for the world point ``(wx, wy)``: its own cell when that is free (and, with ``labels``
    and ``label``, in component ``label``), otherwise the free cell whose centre is nearest to the point
    among those within ``tolerance_m`` (ties: the lower row, then the lower column). ``None`` if there is
    none (or the point is not finite)."""
    if not (math.isfinite(wx) and math.isfinite(wy)):
        return None
    tol = float(tolerance_m) if math.isfinite(tolerance_m) and tolerance_m > 0 else 0.0

    def ok(x, y):
        return not grid.blocked[y, x] and (labels is None or label is None or labels[y, x] == label)

    cx, cy = grid.world_to_cell(wx, wy)
    if grid.in_bounds(cx, cy) and ok(cx, cy):
        return cx, cy
    if tol == 0.0:
        return None
    r = int(math.ceil(tol / grid.resolution)) + 1
    x0, x1 = max(0, cx - r), min(grid.width - 1, cx + r)
    y0, y1 = max(0, cy - r), min(grid.height - 1, cy + r)
    if x0 > x1 or y0 > y1:
        return None
    ys, xs = np.mgrid[y0:y1 + 1, x0:x1 + 1]
    px, py = grid.cell_to_world(xs, ys)
    d = np.hypot(px - wx, py - wy)
    cand = (d <= tol + 1e-9) & ~grid.blocked[y0:y1 + 1, x0:x1 + 1]
    if labels is not None and label is not None:
        cand &= labels[y0:y1 + 1, x0:x1 + 1] == label
    if not cand.any():
        return None
    d = np.where(cand, d, np.inf)
    k = int(np.argmin(d))  # row-major: first minimum = lower row, then lower column
    return int(xs.flat[k]), int(ys.flat[k])


@dataclass(frozen=True)
class PlanAnswer:
    """What ``~make_plan`` answers: ``points`` (N, 2) world metres and ``heading`` (N,) rad, empty when no
    plan; ``reason`` says why not; ``start``/``goal`` the cells used."""

    points: np.ndarray
    heading: np.ndarray
    reason: str = ""
    start: tuple[int, int] | None = None
    goal: tuple[int, int] | None = None


def _empty_answer(reason: str, start=None, goal=None) -> PlanAnswer:
    return PlanAnswer(np.empty((0, 2)), np.empty(0), reason, start, goal)


def plan_between(grid: GridMap, start_xy, goal_xy, tolerance_m: float = 0.0, algorithm: str = "ibjps",
                 planner=None) -> PlanAnswer:
    """The global plan between two world points, as ``~make_plan`` answers it: ``ibjps.plan`` on ``grid``
    from the start's cell to the goal's cell, then ``ibjps.smooth``. ``tolerance_m`` (GetPlan's
    ``tolerance``) lets either end move to the nearest free cell within that distance -- for the goal,
    the nearest one reachable from the start."""

    sx, sy = (float(c) for c in start_xy)
    gx, gy = (float(c) for c in goal_xy)
    if not all(math.isfinite(c) for c in (sx, sy, gx, gy)):
        return _empty_answer(f"start ({sx}, {sy}) or goal ({gx}, {gy}) is not a finite point")
    start = nearest_free_cell(grid, sx, sy, tolerance_m)
    if start is None:
        return _empty_answer(_where(grid, sx, sy, "start", tolerance_m))
    goal = nearest_free_cell(grid, gx, gy, 0.0)
    if tolerance_m > 0:  # the goal cell blocked or cut off from the start: the nearest reachable one
        labels, _ = grid.connected_components()  # = reachability under both movement models
        label = int(labels[start[1], start[0]])
        if goal is None or labels[goal[1], goal[0]] != label:
            goal = nearest_free_cell(grid, gx, gy, tolerance_m, labels, label) or goal
    if goal is None:
        return _empty_answer(_where(grid, gx, gy, "goal", tolerance_m), start)
    planner = planner if planner is not None else Planner(grid)
    res = planner.plan(start, goal, algorithm)
    if not res.found:
        return _empty_answer(f"the goal cell {goal} is unreachable from the start cell {start}", start, goal)
    try:
        sp = smooth(res, grid)
        return PlanAnswer(np.asarray(sp.points), np.asarray(sp.heading), "", start, goal)
    except ValueError:  # cannot happen for a found path; keep the corners rather than fail
        wx, wy = grid.cell_to_world(res.waypoints[:, 0], res.waypoints[:, 1])
        pts = np.column_stack([np.atleast_1d(wx), np.atleast_1d(wy)])
        return PlanAnswer(pts, path_headings(pts), "", start, goal)


def _where(grid: GridMap, x: float, y: float, what: str, tol: float) -> str:
    cell = grid.world_to_cell(x, y)
    within = f" and no free cell within the tolerance {tol:g} m" if tol > 0 else ""
    if not grid.in_bounds(*cell):
        return f"the {what} ({x:g}, {y:g}) m is off the map (bounds {_bounds(grid)}){within}"
    return f"the {what} ({x:g}, {y:g}) m is in an obstacle or unknown cell {cell}{within}"


def _bounds(grid: GridMap) -> str:
    x0, y0, x1, y1 = grid.bounds_m()
    return f"x {x0:g}..{x1:g} m, y {y0:g}..{y1:g} m"


def path_headings(points) -> np.ndarray:
    """Heading (rad) of each point of a polyline: towards the next point (the last repeats the one
    before; a single point gets 0)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    out = np.zeros(len(pts))
    if len(pts) >= 2:
        d = np.diff(pts, axis=0)
        out[:-1] = np.arctan2(d[:, 1], d[:, 0])
        out[-1] = out[-2]
    return out


def scan_to_world(pose, ranges, angle_min: float, angle_increment: float, range_min: float, range_max: float,
                  laser=(0.0, 0.0, 0.0)):
    """A LaserScan as ``(origin_xy, end_xy, hit)`` in the world for ``LocalMap.update_scan``: the beam end
    of every usable reading, ``hit`` where it ended on something (``range_min <= r < range_max``); a beam
    reading ``+inf`` or ``>= range_max`` saw nothing up to ``range_max`` (clears, marks nothing); NaN,
    ``-inf`` and readings below ``range_min`` are dropped. ``laser`` is the laser's pose in the robot's
    base frame. ``None`` when nothing is usable or the pose is not finite."""
    x, y, yaw = (float(c) for c in pose)
    if not all(math.isfinite(c) for c in (x, y, yaw, angle_min, angle_increment, range_max)) or range_max <= 0:
        return None
    r = np.asarray(ranges, dtype=float).reshape(-1)
    ang = angle_min + angle_increment * np.arange(r.size)
    far = (r >= range_max) | (r == np.inf)
    hit = np.isfinite(r) & (r >= range_min) & (r < range_max)
    use = hit | far
    if not use.any():
        return None
    r = np.where(far, range_max, r)[use]
    ang = ang[use]
    lx, ly, lyaw = (float(c) for c in laser)
    c, s = math.cos(yaw), math.sin(yaw)
    ox, oy = x + c * lx - s * ly, y + s * lx + c * ly
    th = yaw + lyaw + ang
    end = np.column_stack([ox + r * np.cos(th), oy + r * np.sin(th)])
    return np.array([ox, oy]), end, hit[use]


# --------------------------------------------------------------------------- the node
_OUTCOME_TEXT = {"goal_reached": "goal reached"}


class _Node:
    """Everything that needs rospy. Callbacks only store what arrived; one control loop (the main thread)
    owns the navigator and the action server's goal, so no callback ever blocks on the planner."""

    def __init__(self, rospy, node: NodeParams, robot, params):
        import actionlib
        from geometry_msgs.msg import PoseStamped, Twist
        from move_base_msgs.msg import MoveBaseAction, MoveBaseActionGoal, MoveBaseFeedback, MoveBaseResult
        from nav_msgs.msg import OccupancyGrid, Odometry, Path
        from nav_msgs.srv import GetPlan, GetPlanResponse
        from sensor_msgs.msg import LaserScan

        self.rospy = rospy
        self.msg = dict(PoseStamped=PoseStamped, Twist=Twist, MoveBaseFeedback=MoveBaseFeedback,
                        MoveBaseResult=MoveBaseResult, MoveBaseActionGoal=MoveBaseActionGoal, Path=Path,
                        GetPlanResponse=GetPlanResponse)
        self.node, self.robot, self.params = node, robot, params
        self.lock = threading.Lock()
        self.grid: GridMap | None = None  # the newest valid map (read by the service thread)
        self.pending_map: GridMap | None = None  # a new map for the control loop
        self.odom = None  # (pose, velocity, receipt time)
        self.scan = None
        self.nav = None
        self.active = False  # an action goal is being driven to
        self.plan_version = None
        self._planner = (None, None)  # (grid, Planner) for make_plan
        self._plan_lock = threading.Lock()
        self._simple_count = 0
        self._last_state = None

        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.plan_pub = rospy.Publisher("~plan", Path, queue_size=1, latch=True)
        self.goal_pub = rospy.Publisher("move_base/goal", MoveBaseActionGoal, queue_size=1)
        self.server = actionlib.SimpleActionServer("move_base", MoveBaseAction, auto_start=False)
        rospy.Subscriber("map", OccupancyGrid, self._guard(self.on_map), queue_size=1)
        rospy.Subscriber("odom", Odometry, self._guard(self.on_odom), queue_size=1)
        if node.use_scan:
            rospy.Subscriber("scan", LaserScan, self._guard(self.on_scan), queue_size=1)
        rospy.Subscriber("move_base_simple/goal", PoseStamped, self._guard(self.on_simple_goal), queue_size=1)
        self.service = rospy.Service("~make_plan", GetPlan, self.on_make_plan)
        self.server.start()

    # ------------------------------------------------------------------ helpers
    def _guard(self, callback):
        """Bad input never kills the node: a callback's exception is logged and forgotten."""
        def run(msg):
            try:
                callback(msg)
            except Exception:
                self.rospy.logerr(f"ibjps: error handling a message on {getattr(msg, '_type', '?')}:\n"
                                  f"{traceback.format_exc()}")
        return run

    def _known_frame(self, frame_id: str) -> bool:
        return frame_id in ("", self.node.global_frame) or frame_id.lstrip("/") == self.node.global_frame

    def _pose_of(self, pose_stamped):
        """``(x, y, yaw or None)`` of a PoseStamped in the global frame, or a string saying what is wrong."""

        frame = pose_stamped.header.frame_id
        if not self._known_frame(frame):
            return f"frame {frame!r} is unknown (this node plans in {self.node.global_frame!r} and has no tf)"
        p, q = pose_stamped.pose.position, pose_stamped.pose.orientation
        x, y = float(p.x), float(p.y)
        if not (math.isfinite(x) and math.isfinite(y)):
            return f"position ({x}, {y}) is not finite"
        try:
            yaw = None if not any((q.x, q.y, q.z, q.w)) else yaw_from_quaternion(q.x, q.y, q.z, q.w)
        except ValueError:
            return "orientation is not finite"
        return x, y, yaw

    def _pose_stamped(self, x, y, yaw, stamp=None):

        ps = self.msg["PoseStamped"]()
        ps.header.frame_id = self.node.global_frame
        ps.header.stamp = stamp if stamp is not None else self.rospy.Time.now()
        ps.pose.position.x, ps.pose.position.y = float(x), float(y)
        q = ps.pose.orientation
        q.x, q.y, q.z, q.w = quaternion_from_yaw(float(yaw))
        return ps

    def _path_msg(self, points, heading=None):
        path = self.msg["Path"]()
        path.header.frame_id = self.node.global_frame
        path.header.stamp = self.rospy.Time.now()
        heading = path_headings(points) if heading is None else heading
        path.poses = [self._pose_stamped(p[0], p[1], h, path.header.stamp) for p, h in zip(points, heading,
                                                                                           strict=True)]
        return path

    def _current_pose(self):
        """``(pose, velocity)`` from the newest Odometry, or ``None`` when there is none or it is stale."""
        with self.lock:
            odom = self.odom
        if odom is None or time.monotonic() - odom[2] > self.node.odom_timeout:
            return None
        return odom[0], odom[1]

    # ------------------------------------------------------------------ callbacks (their own threads)
    def on_map(self, msg):

        frame = msg.header.frame_id
        if not self._known_frame(frame):
            self.rospy.logwarn(f"ibjps: the map is in frame {frame!r}, not global_frame "
                               f"{self.node.global_frame!r}; using it as {self.node.global_frame!r}")
        try:
            grid = grid_from_msg(msg, occupied_thresh=self.node.occupied_thresh, free_thresh=self.node.free_thresh,
                                 unknown=self.node.unknown, name="map")
        except ValueError as exc:
            self.rospy.logerr(f"ibjps: ignoring a malformed OccupancyGrid on {self.rospy.resolve_name('map')}: "
                              f"{exc}; keeping the previous map")
            return
        with self.lock:
            self.grid = grid
            self.pending_map = grid
        self.rospy.loginfo(f"ibjps: new map {grid.width} x {grid.height} cells at {grid.resolution:g} m/cell, "
                           f"origin {tuple(round(v, 6) for v in grid.origin)}")

    def on_odom(self, msg):

        frame = msg.header.frame_id
        if not self._known_frame(frame) and frame.lstrip("/") not in self.node.odom_frames:
            self.rospy.logwarn_throttle(5.0, f"ibjps: ignoring Odometry in frame {frame!r} (known: "
                                             f"{self.node.global_frame!r}, odom_frames {list(self.node.odom_frames)})")
            return
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        try:
            pose = (float(p.x), float(p.y), yaw_from_quaternion(q.x, q.y, q.z, q.w))
        except ValueError:
            pose = (math.nan,) * 3
        vel = (float(msg.twist.twist.linear.x), float(msg.twist.twist.angular.z))
        if not all(math.isfinite(c) for c in pose + vel):
            self.rospy.logwarn_throttle(5.0, f"ibjps: ignoring Odometry with a non-finite pose or twist {pose} {vel}")
            return
        with self.lock:
            self.odom = (pose, vel, time.monotonic())

    def on_scan(self, msg):
        with self.lock:
            self.scan = msg

    def on_simple_goal(self, msg):
        """Forward a PoseStamped (RViz) as a goal of our own action server, as move_base does."""
        goal = self.msg["MoveBaseActionGoal"]()
        now = self.rospy.Time.now()
        goal.header.stamp = now
        goal.goal_id.stamp = now
        self._simple_count += 1
        goal.goal_id.id = f"{self.rospy.get_name()}-simple-{self._simple_count}-{now.to_nsec()}"
        goal.goal.target_pose = msg
        self.goal_pub.publish(goal)

    def on_make_plan(self, req):
        resp = self.msg["GetPlanResponse"]()
        resp.plan.header.frame_id = self.node.global_frame
        resp.plan.header.stamp = self.rospy.Time.now()
        try:
            grid = self.grid
            if grid is None:
                self.rospy.logwarn("ibjps: make_plan: no map received yet: empty plan")
                return resp
            current = self._current_pose() if req.start.header.frame_id == "" else None
            # as move_base: a start without a frame means the robot's pose (when the node has one)
            start = current[0] if current is not None else self._pose_of(req.start)
            goal = self._pose_of(req.goal)
            for what, value in (("start", start), ("goal", goal)):
                if isinstance(value, str):
                    self.rospy.logwarn(f"ibjps: make_plan: {what}: {value}: empty plan")
                    return resp
            tol = float(req.tolerance)
            with self._plan_lock:
                if self._planner[0] is not grid:

                    self._planner = (grid, Planner(grid))
                answer = plan_between(grid, start[:2], goal[:2], tol if math.isfinite(tol) else 0.0,
                                      self.params.global_planner, self._planner[1])
            if answer.reason:
                self.rospy.logwarn(f"ibjps: make_plan: {answer.reason}: empty plan")
                return resp
            resp.plan = self._path_msg(answer.points, answer.heading)
        except Exception:
            self.rospy.logerr(f"ibjps: make_plan failed:\n{traceback.format_exc()}")
        return resp

    # ------------------------------------------------------------------ control loop (main thread)
    def _publish_plan(self, force: bool = False):
        nav = self.nav
        if nav is None:
            return
        version = (id(nav.path), len(nav.history))
        if force or version != self.plan_version:
            self.plan_version = version
            self.plan_pub.publish(self._path_msg(np.asarray(nav.global_path_xy)))

    def _stop(self):
        self.cmd_pub.publish(self.msg["Twist"]())

    def _finish(self, outcome: str, text: str):
        """End the active goal: ``outcome`` in succeeded / aborted / preempted."""
        result = self.msg["MoveBaseResult"]()
        {"succeeded": self.server.set_succeeded, "aborted": self.server.set_aborted,
         "preempted": self.server.set_preempted}[outcome](result, text)
        (self.rospy.loginfo if outcome != "aborted" else self.rospy.logwarn)(f"ibjps: goal {outcome}: {text}")
        self.active = False
        if self.nav is not None:
            self.nav.cancel()
        self._stop()

    def _apply_map(self):

        with self.lock:
            grid, self.pending_map = self.pending_map, None
        if grid is None:
            return
        if self.nav is None:
            self.nav = Navigator(grid, robot=self.robot, params=self.params)
            return
        current = self._current_pose()
        ok = self.nav.update_map(grid, current[0] if current and self.active else None)
        if self.active:
            if ok:
                self.rospy.loginfo("ibjps: re-planned on the new map")
                self._publish_plan()
            else:
                self._finish("aborted", f"the new map leaves no path to the goal ({self.nav.status})")

    def _new_goal(self):
        goal = self.server.accept_new_goal()  # a goal still active is PREEMPTED by this
        self.active = True
        target = self._pose_of(goal.target_pose)
        if isinstance(target, str):
            return self._finish("aborted", f"bad goal: {target}")
        if self.nav is None:
            return self._finish("aborted", f"no map received on {self.rospy.resolve_name('map')} yet")
        current = self._current_pose()
        if current is None:
            return self._finish("aborted", f"no recent robot pose on {self.rospy.resolve_name('odom')} "
                                           f"(in frame {self.node.global_frame!r})")
        x, y, yaw = target
        self.rospy.loginfo(f"ibjps: new goal ({x:g}, {y:g}) m" + ("" if yaw is None else f", yaw {yaw:.3f} rad"))
        if not self.nav.set_goal((x, y), current[0], goal_yaw=yaw, t=self.rospy.get_time()):
            return self._finish("aborted", self.nav.status)
        self._publish_plan(force=True)

    def _drive(self):
        current = self._current_pose()
        if current is None:
            self.rospy.logwarn_throttle(5.0, "ibjps: no recent Odometry: stopping")
            self._stop()
            return
        pose, vel = current
        with self.lock:
            scan, self.scan = self.scan, None
        scan_arg = None
        if scan is not None:
            n = self.node
            scan_arg = scan_to_world(pose, scan.ranges, scan.angle_min, scan.angle_increment, scan.range_min,
                                     scan.range_max, (n.laser_x, n.laser_y, n.laser_yaw))
        cmd = self.nav.step(pose, vel, scan=scan_arg, t=self.rospy.get_time())
        if (cmd.state, cmd.reason) != self._last_state:  # log the navigator's transitions, not every step
            self._last_state = (cmd.state, cmd.reason)
            self.rospy.loginfo(f"ibjps: {cmd.state}" + (f": {cmd.reason}" if cmd.reason else ""))
        self._publish_plan()  # only when the path changed: a re-plan, a recovery's re-plan
        if cmd.state == "goal_reached":
            return self._finish("succeeded", "goal reached")
        if cmd.state == "failed":
            return self._finish("aborted", self.nav.status)
        twist = self.msg["Twist"]()
        twist.linear.x, twist.angular.z = float(cmd.v), float(cmd.w)
        self.cmd_pub.publish(twist)
        fb = self.msg["MoveBaseFeedback"]()
        fb.base_position = self._pose_stamped(*pose)
        self.server.publish_feedback(fb)

    def tick(self):
        self._apply_map()
        if self.server.is_new_goal_available():
            self._new_goal()
        if self.active and self.server.is_preempt_requested() and not self.server.is_new_goal_available():
            self._finish("preempted", "cancelled")
        if self.active and not self.server.is_active():  # cancelled behind our back
            self.active = False
            self.nav.cancel()
            self._stop()
        if self.active:
            self._drive()

    def spin(self):
        rospy = self.rospy
        rate = rospy.Rate(self.params.controller_frequency)
        while not rospy.is_shutdown():
            try:
                self.tick()
            except Exception:
                rospy.logerr(f"ibjps: control step failed:\n{traceback.format_exc()}")
                if self.active:
                    try:
                        self._finish("aborted", "internal error (see the node's log)")
                    except Exception:
                        self.active = False
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                break
            except rospy.ROSTimeMovedBackwardsException:
                continue
        try:
            self._stop()
        except Exception:
            pass


def _warm_up(robot, params) -> None:
    """Load (or compile) every kernel the node uses before it advertises anything, so the first goal and
    the first make_plan are answered at once."""

    grid = GridMap(np.zeros((12, 12), dtype=bool), resolution=0.1)
    plan_between(grid, grid.cell_to_world(1, 1), grid.cell_to_world(10, 10), 0.0, params.global_planner)
    nav = Navigator(grid, robot=robot, params=params)
    pose = (*grid.cell_to_world(1, 1), 0.0)
    if nav.set_goal(grid.cell_to_world(10, 10), pose, t=0.0):
        nav.step(pose, (0.0, 0.0), scan=scan_to_world(pose, [0.5, np.inf], 0.0, 0.1, 0.05, 5.0), t=0.05)


def run(params_file=None, argv=None, name: str = "move_base") -> int:
    """Run the node until ROS shuts down. Parameters: the planners' defaults, then ``params_file`` (YAML,
    the names of ``ibjps/local/default_params.yaml`` plus the node's own), then the node's private ROS
    parameters (``~name``). ``argv``: ROS command-line arguments (remappings such as ``map:=/my_map``)."""

    rospy = import_rospy()
    doc = {}
    if params_file is not None:

        with open(params_file, encoding="utf-8") as fh:
            loaded = yaml.safe_load(fh)
        if loaded is not None and not isinstance(loaded, dict):
            raise ValueError(f"{params_file}: expected a mapping of parameter names to values")
        doc.update(loaded or {})
    rospy.init_node(name, argv=argv, disable_signals=False)
    private = rospy.get_param("~", {})
    doc.update(private if isinstance(private, dict) else {})
    try:
        node, robot, params = split_params(doc, "ibjps ros parameters")
    except ValueError as exc:
        rospy.logfatal(f"ibjps: {exc}")
        raise
    t0 = time.monotonic()
    _warm_up(robot, params)
    rospy.loginfo(f"ibjps: kernels ready in {time.monotonic() - t0:.1f} s; planner {params.global_planner}, "
                  f"controller {params.controller_frequency:g} Hz, global frame {node.global_frame!r}")
    _Node(rospy, node, robot, params).spin()
    return 0


def main(argv=None) -> int:
    """``python -m ibjps.ros1 [--params FILE] [ROS arguments]``."""

    argv = list(sys.argv if argv is None else argv)
    parser = argparse.ArgumentParser(prog="python -m ibjps.ros1", description="the ibjps ROS 1 navigation node")
    parser.add_argument("--params", metavar="FILE", help="YAML parameters (see docs/ros.md)")
    parser.add_argument("--name", default="move_base", help="node name (default: move_base)")
    ros_args = [a for a in argv[1:] if ":=" in a]
    args = parser.parse_args([a for a in argv[1:] if ":=" not in a])

    try:
        return run(args.params, [argv[0], *ros_args], name=args.name)
    except RosUnavailable as exc:
        print(f"ibjps: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:
        print(f"ibjps: error: {exc}", file=sys.stderr)
        return 2
