"""Navigation: the global planner, the Bezier smoothing and the DWA working together, with replanning and
recovery. The simulator (:mod:`ibjps.sim`) and the ROS node (:mod:`ibjps.ros`) both drive a robot through
this one class, so they behave the same.

Per control step (:meth:`Navigator.step`):

1. sensed obstacles enter the :class:`~ibjps.local.costmap.LocalMap`, and those off the known map feed the
   :class:`~ibjps.local.tracker.ObstacleTracker` of moving obstacles;
2. if a newly sensed (static) obstacle now lies on the global path ahead (closer to it than the robot's
   radius), the path is re-planned with the global planner (I-BJPS by default) from the robot's cell on the
   map with the sensed obstacles -- the paper's "real-time re-planning";
3. the robot's progress along the dense global path is tracked (it only moves forward, so the local goal
   never falls back to a waypoint behind the robot); where the path ahead crosses the lane of a shuttle
   whose rhythm is known, too close to its middle to get over in the gap the obstacle leaves, the crossing
   is moved along the lane to where the gap is long enough (:meth:`Navigator._cross_lanes_at_gaps`); the
   local goal is the farthest path point within ``lookahead`` that the robot sees;
4. a robot (nearly) stopped and facing away from the local goal turns on the spot first, unless a moving
   obstacle coming on would reach it before the turn is done; otherwise the DWA chooses (v, w), keeping
   clear of the moving obstacles as the tracker predicts them (capsules along their lines of motion, see
   :func:`~ibjps.local.tracker.predict`, and the whole lane of a shuttle just gone out of sight), no faster,
   when the blind-corner limit is on, than lets the robot stop before an obstacle coming out from where it
   cannot see (:mod:`~ibjps.local.occlusion`);
5. a watchdog turns "no movement for ``oscillation_timeout``" or "no valid trajectory for
   ``controller_patience``" into recovery behaviours (clear far sensed obstacles and replan, rotate in
   place, back off, clear all and replan); after ``max_recoveries`` of them in a row without progress the
   goal fails. Waiting for a moving obstacle to pass does not count (while one holds the robot up: with
   every moving obstacle left out the DWA would drive); but after ``moving_wait_timeout`` (and at least
   ``moving_wait_round_trips`` round trips of the shuttles near) of waiting without progress the path is
   re-planned around the lines the obstacles were seen shuttling along, when there is a way round.

docs/local-planning.md describes each rule and why it is there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ibjps.grid.gridmap import GridMap
from ibjps.local.costmap import SQRT1_2, LocalMap, _pt_seg, prune_with_clearance, segment_clearance
from ibjps.local.dwa import MARGIN_SLACK_M, DWAPlanner, DWAResult, trajectory_free
from ibjps.local.occlusion import blind_speed_limit
from ibjps.local.params import DWAParams
from ibjps.local.robot import FourWheelDiffDrive, wrap_angle
from ibjps.local.tracker import (
    TURN_CONFIRM,
    TURN_MARGIN_M,
    TURN_SETTLED_MARGIN_M,
    ObstacleTracker,
    predict,
    predict_on_lanes,
)

DRIVING = "driving"
GOAL_REACHED = "goal_reached"
RECOVERING = "recovering"
FAILED = "failed"
IDLE = "idle"

#: what Navigator._gate gives for a lane no crossing of which leaves time enough to get over (a shut door)
CLOSED = "closed"

_RECOVERIES = ("clear_and_replan", "rotate", "back_off", "clear_all_and_replan")


@dataclass(frozen=True)
class NavCommand:
    """What :meth:`Navigator.step` decided: a twist and the navigation state."""

    v: float
    w: float
    #: "driving", "goal_reached", "recovering", "failed" or "idle" (no goal).
    state: str
    #: the global path was re-planned in this step.
    replanned: bool = False
    #: why the goal failed, or which recovery is running.
    reason: str = ""
    #: the local goal the DWA aimed at (world metres), if it ran.
    local_goal: tuple[float, float] | None = None
    #: the DWA's decision, if it ran.
    dwa: DWAResult | None = field(default=None, repr=False)
    #: the blind-corner speed limit the DWA ran under (m/s; see :mod:`ibjps.local.occlusion`), if it is on
    #: and the DWA ran.
    speed_limit: float | None = None


@dataclass(frozen=True)
class GlobalPath:
    """A smoothed global path: ``points`` (N, 2) world metres, dense (spacing <= half a cell)."""

    points: np.ndarray
    #: (N,) arc length from the first point, metres.
    s: np.ndarray
    #: the planner's waypoints (cells) before smoothing.
    waypoints: np.ndarray
    #: time (s, the navigator's clock) the path was planned at.
    t: float


def densify(points, spacing: float) -> np.ndarray:
    """The polyline ``points`` with extra points so that no two consecutive ones are farther apart than
    ``spacing`` (a sparse JPS path has waypoints tens of metres apart; a local goal needs finer steps)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        return pts.copy()
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(1, int(math.ceil(math.hypot(*(b - a)) / spacing)))
        t = np.arange(1, n + 1)[:, None] / n
        out.append(a + (b - a) * t)
    return np.concatenate(out)


class Navigator:
    """Drive a :class:`FourWheelDiffDrive` to a goal on a known map with unknown obstacles.

    ``grid`` is the static map the global planner knows. Call :meth:`set_goal`, then :meth:`step` at the
    controller frequency with the robot's pose, velocity and what its sensor saw.
    """

    def __init__(self, grid: GridMap, robot: FourWheelDiffDrive | None = None, params: DWAParams | None = None,
                 algorithm: str | None = None):
        self.robot = robot or FourWheelDiffDrive()
        self.params = params or DWAParams()
        if algorithm is not None:
            self.params = replace(self.params, global_planner=algorithm)
        self.dwa = DWAPlanner(self.robot, self.params)
        self._unstall = DWAPlanner(self.robot, replace(self.params, path_weight=0.0, occdist_weight=0.0))
        self.local_map = LocalMap(grid)
        self.tracker = ObstacleTracker(max_speed=2 * self.robot.max_vel_x + 1.0)
        self._moving_memo = None  # (key, result) of _moving_obstacles for the current step
        self.path: GlobalPath | None = None
        #: every global path planned for the current goal (the first one and the replans), in order.
        self.history: list[GlobalPath] = []
        self.goal: tuple[float, float] | None = None
        self.goal_yaw: float | None = None
        self.state = IDLE
        self.reason = ""
        self.t = 0.0
        self._reset_goal_state()

    # ------------------------------------------------------------------ goal and map
    @property
    def grid(self) -> GridMap:
        return self.local_map.grid

    @property
    def global_path_xy(self) -> np.ndarray:
        """The current smoothed global path, (N, 2) world metres (empty without one)."""
        return np.empty((0, 2)) if self.path is None else self.path.points

    @property
    def status(self) -> str:
        """``state`` and, when there is one, the reason (e.g. ``"failed: goal unreachable"``)."""
        return f"{self.state}: {self.reason}" if self.reason else self.state

    def _reset_goal_state(self):
        self._i = 0
        self._anchor = None  # pose where the oscillation timer last restarted
        self._t_anchor = self.t  # when the anchor was last set (by moving, never by waiting)
        self._t_progress = self.t
        self._remaining_at_plan = math.inf
        self._accepted = set()  # sensed cells the current path was planned with (they do not trigger)
        self._path_blocked = False
        self._t_no_traj = None
        self._t_last_replan = -math.inf
        self._t_replan_failing = None
        self._seen_version = -1
        self._recovery = None  # (name, data) while recovering
        self._recoveries = 0
        self._xy_latched = False
        self._wait = None  # (t, remaining) when progress along the path last was made near moving obstacles
        self._avoid_lanes = False  # plans keep off the lines obstacles were seen shuttling along
        self._gate_memo = {}  # crossings of lanes worked out for the current path (_cross_lanes_at_gaps)
        self._closed_tried = -1  # len(history) when a way round a shut lane was last looked for
        self._shut = []  # (ax, ay, bx, by, radius) of the lanes found shut on the way to this goal

    def set_goal(self, goal_xy, pose, goal_yaw: float | None = None, t: float | None = None) -> bool:
        """Plan to ``goal_xy`` (world metres) from ``pose`` = (x, y, yaw); False (``state = "failed"``, see
        ``reason``) when the goal is off the map, blocked or unreachable. ``goal_yaw`` (rad), if given, is
        reached by turning in place at the goal."""
        if t is not None:
            self.t = float(t)
        self.history = []
        self.path = None
        self._reset_goal_state()
        gx, gy = (float(c) for c in goal_xy)
        if not (math.isfinite(gx) and math.isfinite(gy)):
            return self._fail(f"the goal ({gx}, {gy}) is not a finite point")
        if goal_yaw is not None and not math.isfinite(goal_yaw):
            goal_yaw = None
        self.goal, self.goal_yaw = (gx, gy), goal_yaw
        cell = self.grid.world_to_cell(gx, gy)
        if not self.grid.in_bounds(*cell):
            return self._fail(f"the goal ({gx:g}, {gy:g}) m is off the map")
        if self.grid.blocked[cell[1], cell[0]]:
            return self._fail(f"the goal ({gx:g}, {gy:g}) m is inside an obstacle (cell {cell})")
        self.state = DRIVING
        self.reason = ""
        if not self._replan(pose):
            why = self.reason
            # Only what the laser sees now may close the way: a moving obstacle in the one doorway, seen before
            # the tracker knows it moves (seed 19053 of the suite gave up at 0 s, "no path on the map with 2
            # sensed obstacle cells"). Plan on the known map, and let the replans and recoveries deal with
            # those cells as they do on the way (they are not taken as planned round)
            if not (self.local_map.sensed.any() and self._replan(pose, known_only=True)):
                return self._fail(f"the goal is unreachable from the start ({why})")
            self._accepted = set()
            self._path_blocked = True
        return True

    def cancel(self) -> None:
        """Drop the goal (the next steps brake to a stop)."""
        self.goal = None
        self.path = None
        self.state = IDLE
        self.reason = ""

    def update_map(self, grid: GridMap, pose=None) -> bool:
        """Replace the static map (sensed obstacles are kept when the shape is unchanged) and, with an
        active goal and ``pose``, re-plan. Returns whether a path exists afterwards."""
        old = self.local_map
        self.local_map = LocalMap(grid)
        if old.sensed.shape == self.local_map.sensed.shape:
            self.local_map.sensed[:] = old.sensed
            self.local_map.sensed[self.local_map.static_blocked] = 0
            self.local_map.free_t[:] = old.free_t
        if self.goal is None or pose is None or self.state in (IDLE, GOAL_REACHED, FAILED):
            return self.path is not None
        return self._replan(pose)

    def _fail(self, reason: str) -> bool:
        self.state = FAILED
        self.reason = reason
        return False

    # ------------------------------------------------------------------ global planning
    def _free_cell_near(self, x: float, y: float, blocked: np.ndarray, radius_cells: int = 2):
        cx, cy = self.grid.world_to_cell(x, y)
        best = None
        for dy in range(-radius_cells, radius_cells + 1):
            for dx in range(-radius_cells, radius_cells + 1):
                qx, qy = cx + dx, cy + dy
                if 0 <= qx < self.grid.width and 0 <= qy < self.grid.height and not blocked[qy, qx]:
                    wx, wy = self.grid.cell_to_world(qx, qy)
                    d = math.hypot(wx - x, wy - y)
                    if best is None or d < best[0]:
                        best = (d, (qx, qy))
        return None if best is None else best[1]

    def _replan(self, pose, around_lanes_only: bool = False, lanes=None, known_only: bool = False) -> bool:
        """Plan from the robot's cell to the goal on the static map plus the sensed obstacles (keeping off the
        learnt lanes of moving obstacles once ``_avoid_lanes`` is set, or off ``lanes`` when given, where there
        is a way round them). ``around_lanes_only``: plan only if there are lanes and a way round them, else
        return False. ``known_only``: on the static map alone."""
        from ibjps.path.metrics import dense_cells
        from ibjps.path.smooth import smooth
        from ibjps.planner import Planner
        from ibjps.search.presets import resolve

        base = blocked = self.local_map.static_blocked.copy() if known_only else self._without_moving()
        start_radius = 2
        if self._avoid_lanes or lanes is not None:
            lanes = self._lane_cells(lanes)
            lane_start = self._start_radius()
            if lanes.any() and self._plan_exists(pose, blocked | lanes, lane_start):
                blocked = blocked | lanes
                start_radius = lane_start
            elif around_lanes_only:
                return False
        self._t_last_replan = self.t
        grid = self.grid.replace(blocked=blocked)
        start = self._free_cell_near(pose[0], pose[1], blocked, start_radius)
        goal = self.grid.world_to_cell(*self.goal)
        if start is None:
            self.reason = "the robot is surrounded by obstacles"
            return False
        if blocked[goal[1], goal[0]]:
            self.reason = "a sensed obstacle covers the goal"
            return False
        pruned = resolve(self.params.global_planner).prune
        res_m = self.grid.resolution
        radius = self.robot.outer_radius_m + self.params.safety_margin
        # The robot has a radius. On a grid finer than the robot, plan on the map inflated by it (as
        # move_base's global costmap does): the centres of the cells left free are then at least
        # inflation - res/sqrt(2) from every obstacle. Where inflation closes the way (a doorway barely wider
        # than the robot, or the robot's own cell next to a wall), fall back to smaller inflations, down to
        # none. A path through cell centres keeps half a cell of clearance by itself.
        res = None
        for inflation in (radius + res_m * SQRT1_2, radius, 0.0):
            if inflation <= 0.5 * res_m and inflation > 0.0:
                continue  # inflating by less than half a cell blocks nothing on this grid
            plan_grid = grid.inflate(inflation) if inflation > 0 else grid
            pb = plan_grid.blocked
            if pb[start[1], start[0]] or pb[goal[1], goal[0]]:
                continue
            res = Planner(plan_grid).plan(start, goal, self.params.global_planner, prune=False)
            if res.found:
                break
        if res is None or not res.found:
            self.reason = f"no path on the map with {int(self.local_map.sensed.sum())} sensed obstacle cells"
            return False
        clearance = min(radius, max(0.5 * res_m, inflation - res_m * SQRT1_2))
        # the pruning's line of sight must keep that clearance (the plain rule lets a segment graze a
        # corner), and so must the smoothed curves
        waypoints = np.asarray(res.waypoints, dtype=np.int64)
        if pruned:
            waypoints = prune_with_clearance(blocked, dense_cells(waypoints).astype(np.int64), clearance / res_m)
        pts = self._cells_to_world(waypoints)
        try:
            sp = smooth(waypoints, grid)
            if np.all(LocalMap(grid).clearance(sp.points, cap_m=radius + 1.0) >= clearance - 1e-9):
                pts = sp.points
        except ValueError:  # a degenerate path: follow the waypoints themselves
            pass
        # A plan that keeps off the lanes may start a few cells from a robot waiting in one, and the straight
        # line to that start can cross a wall (seeds 3067 and 15074 of the suite: the robot stood at a corner
        # for ever, aiming into the wall). Join the robot to it along the map without the lanes: the robot
        # must cross the lane's edge there anyway, and the DWA times that against the obstacle.
        lead = self._lead_in(pose, start, base)
        if lead is not None:
            pts = np.concatenate([lead[:-1], pts])
        join_blocked = blocked if lead is None else base  # the lead-in crosses the lane's edge
        # begin at the robot and end exactly at the goal, so the path covers the whole way. The path starts
        # at the centre of the robot's cell, which may lie behind or beside the robot: join the path at the
        # farthest of its first points (two cells' worth) that the robot reaches in a straight line keeping
        # its clearance, or the Goal and Path terms would pull the robot back to that centre first
        pts = densify(np.concatenate([pts, [list(self.goal)]]), self.grid.resolution / 2)
        here = np.array([float(pose[0]), float(pose[1])])
        g_here = self.local_map.to_grid([here])[0]
        g_head = self.local_map.to_grid(pts[:min(len(pts), 5)])
        need = clearance / res_m
        k = 0
        for m in range(len(g_head) - 1, 0, -1):
            if (segment_clearance(join_blocked, g_here[0], g_here[1], g_head[m, 0], g_head[m, 1], need + 1e-6)
                    >= need):
                k = m
                break
        pts = np.concatenate([[here], pts[k:]])
        pts = densify(pts, self.grid.resolution / 2)
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        self.path = GlobalPath(pts, s, waypoints, self.t)
        self.history.append(self.path)
        self._i = 0
        self._remaining_at_plan = float(s[-1])
        # a pruned path may graze the corner of a sensed cell it was planned around: those cells are known
        # to the plan and must not trigger another replan of the same path
        self._accepted = self._sensed_near_path()
        self._t_replan_failing = None
        self._seen_version = self.local_map.version
        self.reason = ""
        return True

    def _lead_in(self, pose, start, base: np.ndarray) -> np.ndarray | None:
        """(K, 2) world points from the robot's cell to the plan's ``start`` cell on ``base`` (the map without
        the lanes), or None when ``start`` is the robot's cell or no way is found. (Even a diagonal neighbour
        needs it: the move may cut the corner of a wall.)"""
        from ibjps.path.metrics import dense_cells
        from ibjps.planner import Planner

        own = self._free_cell_near(pose[0], pose[1], base)
        if own is None or tuple(own) == tuple(start):
            return None
        res = Planner(self.grid.replace(blocked=base)).plan(own, start, "astar", prune=False)
        if not res.found:
            return None
        return self._cells_to_world(dense_cells(np.asarray(res.waypoints, dtype=np.int64)))

    #: Where the path crosses a shuttle's lane decides how long the robot waits there. Crossing at the lane's
    #: middle, the robot must get across while the obstacle is away at either end; next to an end, while it
    #: is at the other one; beyond an end, never waits. When the gap at the path's crossing (the time per
    #: round trip the obstacle stays farther than its radius plus the robot's) is too short to get across
    #: from rest (plus GATE_REACTION_S), the crossing is moved along the lane to the point of the passage
    #: with the longest gap, if that one is long enough, once the lane is within GATE_LOOKAHEAD_M ahead.
    GATE_REACTION_S, GATE_LOOKAHEAD_M, GATE_STEP_M, GATE_CLEAR_M, GATE_JOIN_M = 0.5, 4.0, 0.05, 0.1, 3.0

    def _cross_lanes_at_gaps(self, pose) -> bool:
        """Move the path's crossing of a lane ahead to where its obstacle leaves the longest gap (see
        GATE_REACTION_S): the path runs straight across the band the obstacle sweeps there. Where no crossing
        leaves time enough, plan round the lanes if there is a way. True when the path was changed."""
        # lanes whose two ends are confirmed (each seen TURN_CONFIRM times), not only settled ones (four
        # times each): the robot stood at the shut door of suite run 5092 (a 0.56 m/s shuttle) from 27 s,
        # when its lane was known, to 41 s, when it settled and the robot went round, and timed out on the
        # way; confirmed, it is gone round at 32 s. Such a lane is timed here as if settled; the DWA's
        # prediction, wider until it is, still has the last word on when to go
        lanes = self.tracker.settled_lanes(TURN_CONFIRM)
        base, closed = None, []
        for lane in lanes:
            run = self._band_run(lane)
            if run is None:
                continue
            if base is None:  # the moving obstacles' cells left out: the crossing times those
                base = self._without_moving()
            # the same lane (to 5 cm), path (the number of paths so far) and crossing give the same gate
            key = (len(self.history), *run, *(round(float(c) / 0.05) for c in lane))
            if key not in self._gate_memo:
                if len(self._gate_memo) > 64:
                    self._gate_memo.clear()
                self._gate_memo[key] = self._gate(lane, *run, base)
            gate = self._gate_memo[key]
            if gate is CLOSED:
                closed.append(lane)
            elif gate is not None and self._route_through(gate, *run, base):
                return True
        if closed and self._closed_tried != len(self.history):
            # a lane ahead is a shut door: no crossing of it leaves time to get over from rest. Waiting there
            # for the moving-obstacle timeout only loses time before the way round (seed 9087 of the suite
            # waited 10 s at a 1.1 m lane at 1.1 m/s, took the 61 m way round and timed out 7 m short). Round
            # the shut lanes only (the way round may cross another lane, at a gap: 9087's does), and every
            # one found shut on the way to this goal: round one alone, the plan went through another, and
            # round that one through the first, a new path every step (seed 9082 in a trial)
            self._closed_tried = len(self.history)  # once per path: a failed plan is not retried each step
            for lane in closed:
                if not any(math.dist(lane[:2], q[:2]) + math.dist(lane[2:4], q[2:4]) < 1.0 for q in self._shut):
                    self._shut.append(tuple(float(c) for c in lane[:5]))
            if self._replan(pose, around_lanes_only=True, lanes=self._shut):
                self._wait = None
                return True
        return False

    def _band_run(self, lane) -> tuple[int, int] | None:
        """``(i0, i1)``: the first run of path points ahead within the band ``lane``'s obstacle sweeps (its
        radius plus the robot's and the safety margin of its segment), or None: no such run starts ahead
        within GATE_LOOKAHEAD_M, the robot is in it already (the DWA times that), or the path ends in it (the
        goal is on the lane)."""
        ax, ay = lane[0], lane[1]
        L, ex, ey, D = self._lane_frame(lane)
        if L < 1e-6:
            return None
        pts, s, i = self.path.points, self.path.s, self._i
        ahead = pts[i:]
        u = np.clip((ahead[:, 0] - ax) * ex + (ahead[:, 1] - ay) * ey, 0.0, L)
        inside = np.hypot(ahead[:, 0] - ax - u * ex, ahead[:, 1] - ay - u * ey) < D
        if not inside.any():
            return None
        i0 = i + int(np.argmax(inside))
        out = ~inside[i0 - i:]
        if i0 == i or s[i0] - s[i] > self.GATE_LOOKAHEAD_M or not out.any():
            return None
        return i0, i0 + int(np.argmax(out)) - 1

    def _lane_frame(self, lane) -> tuple[float, float, float, float]:
        """``(L, ex, ey, D)`` of ``lane`` = (ax, ay, bx, by, radius, ...): its length, its unit direction a-b
        (0, 0 when it has no length), and how far the robot's centre keeps from its line (the obstacle's radius
        plus the robot's and the safety margin)."""
        ax, ay, bx, by, radius = lane[:5]
        L = math.hypot(bx - ax, by - ay)
        ex, ey = ((bx - ax) / L, (by - ay) / L) if L >= 1e-6 else (0.0, 0.0)
        return L, ex, ey, radius + self.robot.outer_radius_m + self.params.safety_margin

    def _clear(self, p, q, base: np.ndarray) -> bool:
        """The segment p-q (world metres) keeps the robot's radius and safety margin, and a little more (so
        the DWA can follow it), from every cell of ``base``."""
        need = (self.robot.outer_radius_m + self.params.safety_margin + 0.03) / self.grid.resolution
        g = self.local_map.to_grid([p, q])
        return segment_clearance(base, g[0, 0], g[0, 1], g[1, 0], g[1, 1], need + 1e-6) >= need

    def _gate(self, lane, i0: int, i1: int, base: np.ndarray):
        """``(p1, g, p2)``: the straight crossing of ``lane``'s band, from edge to edge through the point g of
        its line, that leaves the longest gap, when the path's own crossing of the points ``i0..i1`` leaves
        too short a gap and this one does not (see GATE_REACTION_S); CLOSED when none leaves gap enough; else
        (the path's own crossing will do, or the path does not run across the lane) None. Two directions are tried:
        square to the lane (the shortest way over) and the path's own (the passage's, usually, where a wall
        is not square to the lane)."""
        ax, ay, speed = lane[0], lane[1], lane[5]
        if speed <= 0.0:
            return None
        L, ex, ey, D = self._lane_frame(lane)
        # where the obstacle may run: a lane reaches TURN_MARGIN_M beyond its turning points, the prediction
        # TURN_SETTLED_MARGIN_M beyond settled ones
        inset = TURN_MARGIN_M - TURN_SETTLED_MARGIN_M
        run_lo, run_hi = inset, max(inset, L - inset)

        def gap(uu):  # s per round trip the obstacle's centre stays farther than D from uu
            if uu - D >= run_hi or uu + D <= run_lo:
                return math.inf
            return 2.0 * max(uu - D - run_lo, run_hi - uu - D, 0.0) / speed

        pts = self.path.points
        chord = pts[i1 + 1] - pts[i0 - 1]
        if float(np.hypot(*chord)) < 1e-9:
            return None
        chord = chord / float(np.hypot(*chord))
        normal = np.array([-ey, ex]) * (1.0 if chord[0] * -ey + chord[1] * ex >= 0 else -1.0)
        run = pts[i0:i1 + 1]
        m = int(np.argmin(np.abs((run[:, 0] - ax) * -ey + (run[:, 1] - ay) * ex)))
        u0 = float((run[m, 0] - ax) * ex + (run[m, 1] - ay) * ey)
        # the time the path's own crossing needs, at the angle it crosses at
        across0 = max(abs(chord[0] * -ey + chord[1] * ex), 0.5)
        need0 = self._crossing_time(2.0 * (D + self.GATE_CLEAR_M) / across0) + self.GATE_REACTION_S
        if gap(u0) >= need0:
            return None  # the path's own crossing will do
        step, best = self.GATE_STEP_M, None
        for c in (normal, chord):
            across = abs(c[0] * -ey + c[1] * ex)  # the sine of the angle between crossing and lane
            if across < 0.5:
                continue  # the path runs along the lane rather than across it
            half = (D + self.GATE_CLEAR_M) / across  # along c, from the lane's line to the band's edge

            def ends(uu, c=c, half=half):
                g = np.array([ax + uu * ex, ay + uu * ey])
                return g - half * c, g, g + half * c

            def free(uu):
                p1, _, p2 = ends(uu)
                return self._clear(p1, p2, base)

            # the stretch of the lane's line the crossing fits in, round where the path crosses it
            start = next((u0 + k * sgn * step for k in range(int(0.5 / step) + 1) for sgn in (1, -1)
                          if free(u0 + k * sgn * step)), None)
            if start is None:
                continue
            lo = hi = start  # (no farther out than the first point the obstacle never comes near)
            while lo - step > -D - 2.0 and not math.isinf(gap(lo)) and free(lo - step):
                lo -= step
            while hi + step < L + D + 2.0 and not math.isinf(gap(hi)) and free(hi + step):
                hi += step
            cand = np.arange(lo, hi + 1e-9, step)
            score = np.array([min(gap(uu), 1e3) for uu in cand]) - 1e-3 * np.abs(cand - u0)  # the nearer of equals
            k = int(np.argmax(score))
            need = self._crossing_time(2.0 * half) + self.GATE_REACTION_S
            if best is None or score[k] > best[0]:
                best = (score[k], gap(float(cand[k])), need, ends(float(cand[k])))
        if best is None:
            return None
        if best[1] < best[2]:
            return CLOSED  # no crossing leaves time enough
        return best[3]

    def _crossing_time(self, d: float) -> float:
        """Seconds to drive ``d`` metres from rest, accelerating at ``acc_lim_x`` up to ``max_vel_x``."""
        v, a = self.robot.max_vel_x, self.robot.acc_lim_x
        if d <= v * v / (2.0 * a):
            return math.sqrt(2.0 * d / a)
        return v / a + (d - v * v / (2.0 * a)) / v

    def _route_through(self, gate, i0: int, i1: int, base: np.ndarray) -> bool:
        """Replace the path's points ``i0..i1`` by the crossing ``gate`` = (p1, g, p2), joined to the last
        point before that sees p1 and the farthest after (within GATE_JOIN_M) that p2 sees. False, path
        unchanged, when a join is not clear."""
        p1, g, p2 = gate
        pts, s, i = self.path.points, self.path.s, self._i
        k1 = next((k for k in range(i0 - 1, i - 1, -1) if self._clear(pts[k], p1, base)), None)
        k2 = None
        for k in range(i1 + 1, len(pts)):
            if s[k] - s[i1] > self.GATE_JOIN_M or not self._clear(p2, pts[k], base):
                break
            k2 = k
        if k1 is None or k2 is None:
            return False
        new = densify(np.concatenate([pts[i:k1 + 1], [p1, g, p2], pts[k2:]]), self.grid.resolution / 2)
        ns = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(new, axis=0).T))])
        self.path = GlobalPath(new, ns, self.path.waypoints, self.t)
        self.history.append(self.path)
        self._i = 0
        self._accepted = self._sensed_near_path()
        return True

    def _cells_to_world(self, cells: np.ndarray) -> np.ndarray:
        """(N, 2) world points of the centres of ``cells`` (N, 2) ``(x, y)``."""
        return np.stack(self.grid.cell_to_world(cells[:, 0], cells[:, 1]), axis=1)

    def _lane_cells(self, lanes=None) -> np.ndarray:
        """(H, W) bool: the cells any part of which lies within a shuttling obstacle's radius of its line
        (``lanes``, rows ``(ax, ay, bx, by, radius, ...)``; default :meth:`ObstacleTracker.lanes`), leaving out
        lines that hold the goal (they must be crossed). A lane may cover the robot, which waits at its edge: a
        plan then starts outside it (:meth:`_start_radius`)."""
        mask = np.zeros(self.local_map.sensed.shape, dtype=bool)
        res = self.grid.resolution
        H, W = mask.shape
        goal = self.grid.world_to_cell(*self.goal)
        for ax, ay, bx, by, r, *_ in self.tracker.lanes() if lanes is None else lanes:
            reach = r + res * SQRT1_2  # a cell whose centre is this close may touch the capsule
            (ga, gb) = self.local_map.to_grid([[ax, ay], [bx, by]])
            lo = np.floor(np.minimum(ga, gb) - reach / res).astype(int)
            hi = np.ceil(np.maximum(ga, gb) + reach / res).astype(int)
            ys, xs = np.mgrid[max(lo[1], 0):min(hi[1], H - 1) + 1, max(lo[0], 0):min(hi[0], W - 1) + 1]
            if xs.size == 0:
                continue
            e = gb - ga
            L2 = float(e @ e) or 1.0
            u = np.clip(((xs - ga[0]) * e[0] + (ys - ga[1]) * e[1]) / L2, 0.0, 1.0)
            near = np.hypot(xs - ga[0] - u * e[0], ys - ga[1] - u * e[1]) * res <= reach
            lane = np.zeros_like(mask)
            lane[ys[near], xs[near]] = True
            if 0 <= goal[0] < W and 0 <= goal[1] < H and lane[goal[1], goal[0]]:
                continue
            mask |= lane
        return mask

    def _start_radius(self) -> int:
        """How far (cells) the start of a plan with the lanes blocked may be from the robot's cell: far
        enough to leave a lane the robot waits in (its radius and a cell's half diagonal), at least the two
        cells of any plan."""
        r = max((lane[4] for lane in self.tracker.lanes()), default=0.0)
        return max(2, int(math.ceil(r / self.grid.resolution + SQRT1_2)) + 1)

    def _plan_exists(self, pose, blocked: np.ndarray, radius_cells: int = 2) -> bool:
        """The robot's cell and the goal are connected on ``blocked``. 4-connected components: a diagonal
        move that cuts no corner needs both cardinal cells beside it free, so these are exactly the
        planner's components."""
        from scipy import ndimage

        start = self._free_cell_near(pose[0], pose[1], blocked, radius_cells)
        goal = self.grid.world_to_cell(*self.goal)
        if start is None or blocked[goal[1], goal[0]]:
            return False
        labels, _ = ndimage.label(~blocked)
        return labels[start[1], start[0]] == labels[goal[1], goal[0]]

    def _wait_for_moving(self, pose, moving_near: bool, remaining: float) -> bool:
        """Track progress while moving obstacles are near; after each ``moving_wait_timeout`` without half a
        metre of progress, plan around the lines they shuttle along (a lane learnt meanwhile counts too).
        True when it re-planned."""
        if not moving_near or self.params.moving_wait_timeout <= 0:
            self._wait = None
            return False
        if self._wait is None or remaining < self._wait[1] - 0.5:
            self._wait = (self.t, remaining)
            return False
        waited = self.t - self._wait[0]
        # the round trips (a pass over the lanes) are asked only once the timeout is up
        if waited < self.params.moving_wait_timeout or waited < self._round_trips_near(pose):
            return False
        self._avoid_lanes = True  # from now on every plan keeps off them where it can
        self._wait = (self.t, remaining)
        if not self._replan(pose, around_lanes_only=True):
            return False
        self._wait = None
        return True

    def _round_trips_near(self, pose) -> float:
        """``moving_wait_round_trips`` times the longest round trip of the shuttles whose learnt lanes lie
        within the DWA's reach and a metre of the robot (where ``moving_near`` looks), s; 0 when none do. Seed 7092
        of the suite: a robot waiting 7.7 m from its goal at a shuttle of 0.47 m/s on a 2.3 m lane (9.8 s
        there and back) gave up after 13 s and took a 61 m way round, just as the gap came."""
        k = self.params.moving_wait_round_trips
        if k <= 0:
            return 0.0
        x, y = pose[0], pose[1]
        out = 0.0
        for ax, ay, bx, by, _r, trip in self.tracker.lane_round_trips():
            if math.isfinite(trip) and _pt_seg(x, y, ax, ay, bx, by) <= self.dwa.reach + 1.0:
                out = max(out, k * trip)
        return out

    #: a sensed cell seen free this recently (seconds) can hold a moving obstacle
    DYNAMIC_MEMORY_S = 5.0

    def _moving_obstacles(self) -> tuple[list, np.ndarray]:
        """``(tracks, cells)``: the tracker's moving tracks that hold a cell a beam saw free within the
        last few seconds, and the (H, W) mask of those cells. A static obstacle is never seen free, so however
        its centroid jitters as the robot's view of it changes, it is never taken for a moving one."""
        # asked several times per step (replan check, planning, DWA): computed once per step and map state
        key = (self.t, self.local_map.version, id(self.tracker.tracks))
        if self._moving_memo is not None and self._moving_memo[0] == key:
            return self._moving_memo[1]
        result = self._find_moving_obstacles()
        self._moving_memo = (key, result)
        return result

    def _find_moving_obstacles(self) -> tuple[list, np.ndarray]:
        mask = np.zeros(self.local_map.sensed.shape, dtype=bool)
        tracks = self.tracker.moving_tracks(dynamic_s=self.DYNAMIC_MEMORY_S)
        if not tracks:
            return [], mask
        recent = (self.local_map.sensed != 0) & (self.local_map.free_t >= self.t - self.DYNAMIC_MEMORY_S)
        cells = np.argwhere(recent)
        if len(cells) == 0:
            return [], mask
        g = self.local_map.to_grid([[tr.x, tr.y] for tr in tracks])
        r = np.array([tr.radius for tr in tracks]) / self.grid.resolution + 0.75
        near = np.hypot(cells[:, None, 1] - g[None, :, 0], cells[:, None, 0] - g[None, :, 1]) <= r[None, :]
        mask[cells[near.any(axis=1), 0], cells[near.any(axis=1), 1]] = True
        return [tr for tr, keep in zip(tracks, near.any(axis=0), strict=True) if keep], mask

    def _predicted(self, moving) -> np.ndarray:
        """(K, sim_steps, 6) capsules where the DWA must not be (see :func:`predict`): the moving tracks, and
        the whole lane of each one just lost from sight (:meth:`ObstacleTracker.lost_lanes`), where it may
        still be: without that a robot beside a lane crossed it while the obstacle was hidden behind a
        corner, and the obstacle came back (seed 9021 of the suite)."""
        times, growth = self.dwa.times(), self.params.moving_uncertainty
        predicted = predict(moving, times, growth)
        lanes = self.tracker.lost_lanes(self.t)
        if not len(lanes):
            return predicted
        return np.concatenate([predicted, predict_on_lanes(lanes, times, growth)])

    def _without_moving(self) -> np.ndarray:
        """(H, W) bool: the local map's blocked cells without those of the tracked moving obstacles (what the
        global planner plans on)."""
        return self.local_map.blocked & ~self._transient()

    def _transient(self) -> np.ndarray:
        """(H, W) bool: sensed cells that hold a tracked moving obstacle (see :meth:`_moving_obstacles`). They
        do not trigger a replan and are not planned around (the DWA waits for them to pass)."""
        return self._moving_obstacles()[1]

    def _sensed_near_path(self, start_index: int = 0) -> set:
        """Sensed cells (x, y) closer than the robot's outer radius to the global path from ``start_index``
        on (within ``replan_check_distance`` when that is set)."""
        if self.path is None:
            return set()
        sensed = np.argwhere((self.local_map.sensed != 0) & ~self._transient())  # (row, col)
        if len(sensed) == 0:
            return set()
        s, i = self.path.s, start_index
        end = len(s) if self.params.replan_check_distance <= 0 else int(
            np.searchsorted(s, s[i] + self.params.replan_check_distance)) + 1
        ahead = self.local_map.to_grid(self.path.points[i:end])  # grid units
        r = self.robot.outer_radius_m / self.grid.resolution
        lo, hi = ahead.min(axis=0) - r - 1, ahead.max(axis=0) + r + 1
        sensed = sensed[(sensed[:, 1] >= lo[0]) & (sensed[:, 1] <= hi[0]) & (sensed[:, 0] >= lo[1])
                        & (sensed[:, 0] <= hi[1])]
        near = np.zeros(len(sensed), dtype=bool)
        # exact distance from each path point to each sensed square, in chunks to bound memory
        for k in range(0, len(ahead), 256):
            a = ahead[k:k + 256]
            dx = np.maximum(np.abs(a[:, None, 0] - sensed[None, :, 1]) - 0.5, 0.0)
            dy = np.maximum(np.abs(a[:, None, 1] - sensed[None, :, 0]) - 0.5, 0.0)
            near |= np.any(np.hypot(dx, dy) < r, axis=0)
        return {(int(c[1]), int(c[0])) for c in sensed[near]}

    def path_blocked(self) -> bool:
        """A newly sensed obstacle (one the path was not planned around) is closer than the robot's radius
        to the global path ahead of the robot."""
        return bool(self._sensed_near_path(self._i) - self._accepted)

    # ------------------------------------------------------------------ control step
    def _track(self, x: float, y: float) -> None:
        """Move the progress index forward to the nearest path point in a window ahead (never back)."""
        pts, s = self.path.points, self.path.s
        i = self._i
        window_end = int(np.searchsorted(s, s[i] + 2.0 * self.dwa.reach + 1.0)) + 1
        seg = pts[i:window_end]
        j = i + int(np.argmin(np.hypot(seg[:, 0] - x, seg[:, 1] - y)))
        self._i = max(i, j)

    def _local_goal(self, x: float, y: float, margin: float = 0.0) -> tuple[int, int, tuple[float, float]]:
        """``(j_look, j, local_goal)``: the path index ``lookahead`` metres ahead along the path, and the
        farthest path point up to it that the robot sees -- the straight line to it keeps the robot's radius
        plus ``margin`` from every obstacle. The Heading term aims at the visible point (one behind a wall
        would pull the robot into the wall while the path goes round it); the Goal and Path terms use the
        path up to ``j_look``."""
        pts, s = self.path.points, self.path.s
        look = self.params.lookahead or self.dwa.reach
        j_max = min(len(s) - 1, int(np.searchsorted(s, s[self._i] + look)))
        k = self._farthest_in_sight((x, y), pts[self._i + 1:j_max + 1], margin)
        j = self._i + 1 + k if k >= 0 else min(self._i + 1, len(s) - 1)
        return j_max, j, (float(pts[j, 0]), float(pts[j, 1]))

    def _farthest_in_sight(self, a, points, margin: float = 0.0) -> int:
        """Index of the last of ``points`` (world metres) that the straight line from ``a`` reaches keeping
        the robot's radius plus ``margin`` from every obstacle, or -1 if none."""
        if len(points) == 0:
            return -1
        blocked, _ = self.local_map.arrays()
        need = (self.robot.outer_radius_m + margin) / self.grid.resolution
        g = self.local_map.to_grid(np.vstack([np.reshape(a, (1, 2)), np.reshape(points, (-1, 2))]))
        for k in range(len(g) - 1, 0, -1):
            if segment_clearance(blocked, g[0, 0], g[0, 1], g[k, 0], g[k, 1], need + 1e-6) >= need:
                return k - 1
        return -1

    def _past_goal(self, x: float, y: float, margin: float = 0.0) -> tuple[float, float] | None:
        """A local goal ``2 xy_goal_tolerance`` beyond the goal, on the line from the robot through it, if the
        robot sees it (as :meth:`_local_goal`). The goal counts as reached anywhere within the tolerance, but
        a DWA aimed at the goal itself approaches it exponentially: the constant-velocity trajectory that
        ends on it is the best, at v = distance / sim_time, so the last metre took seconds (two suite runs
        timed out within 0.7 m of the goal). Aimed past it, the robot enters the tolerance circle at about
        3 x tolerance / sim_time (0.45 m/s by default) and brakes to a stop inside it. Where a wall stands
        that close behind the goal, the farthest of 1/2 and 1/4 of that distance the robot sees (seed 3067
        timed out 0.06 m outside the tolerance, crawling towards a goal half a metre from the map's edge)."""
        gx, gy = self.goal
        d = math.hypot(gx - x, gy - y)
        if d < 1e-9:
            return None
        reach = 2.0 * self.params.xy_goal_tolerance
        candidates = [(gx + (gx - x) / d * f * reach, gy + (gy - y) / d * f * reach) for f in (0.25, 0.5, 1.0)]
        k = self._farthest_in_sight((x, y), candidates, margin)
        return candidates[k] if k >= 0 else None

    def step(self, pose, velocity=(0.0, 0.0), obstacle_xy=None, scan=None, t: float | None = None) -> NavCommand:
        """One control step. ``pose`` = (x, y, yaw), ``velocity`` = (v, w) measured; ``obstacle_xy`` (N, 2)
        obstacle points (world metres) to mark; ``scan`` = (origin_xy, end_xy, hit) of a laser scan (see
        :meth:`LocalMap.update_scan`); ``t`` the time in seconds (default: one control period later)."""
        self.t = self.t + self.params.control_period if t is None else float(t)
        pose = tuple(float(c) for c in pose)
        velocity = tuple(float(c) if math.isfinite(c) else 0.0 for c in velocity)
        if not all(math.isfinite(c) for c in pose):
            v, w = self.dwa.brake(*velocity)
            return NavCommand(v, w, self.state, reason="the pose is not finite: braking")
        seen = []
        if scan is not None:
            self.local_map.update_scan(*scan, t=self.t)
            end, hit = np.asarray(scan[1], dtype=float).reshape(-1, 2), np.asarray(scan[2], dtype=bool).reshape(-1)
            seen.append(end[hit])
        if obstacle_xy is not None and len(obstacle_xy):
            self.local_map.mark_points(obstacle_xy)
            seen.append(np.asarray(obstacle_xy, dtype=float).reshape(-1, 2))
        if seen:  # obstacles off the known map feed the tracker of moving obstacles
            pts = np.concatenate(seen)
            g = np.floor(self.local_map.to_grid(pts) + 0.5).astype(np.int64)
            on = (g[:, 0] >= 0) & (g[:, 1] >= 0) & (g[:, 0] < self.grid.width) & (g[:, 1] < self.grid.height)
            known = np.zeros(len(pts), dtype=bool)
            known[on] = self.local_map.static_blocked[g[on, 1], g[on, 0]]
            keep = on & ~known
            # a point in a cell a beam crossed shortly before is on something that moved there; an unknown
            # static obstacle's cells are never crossed, so however its centroid jitters as the robot's view
            # of it changes, it never becomes a moving track
            seen_free = self.local_map.free_t[g[keep, 1], g[keep, 0]] >= self.t - self.DYNAMIC_MEMORY_S
            origin = np.asarray(scan[0], dtype=float).reshape(-1)[:2] if scan is not None else pose[:2]
            self.tracker.update(pts[keep], self.t, dynamic=seen_free, origin=origin)
        if self.state in (IDLE, FAILED, GOAL_REACHED) or self.goal is None or self.path is None:
            v, w = self.dwa.brake(*velocity)
            return NavCommand(v, w, self.state if self.goal is not None else IDLE, reason=self.reason)

        x, y, yaw = pose
        p = self.params
        # ------------------------------------------------ goal reached? (xy latched, then the yaw)
        if self._xy_latched or math.hypot(x - self.goal[0], y - self.goal[1]) <= p.xy_goal_tolerance:
            self._xy_latched = True
            if self.goal_yaw is None or abs(wrap_angle(self.goal_yaw - yaw)) <= p.yaw_goal_tolerance:
                self.state, self.reason = GOAL_REACHED, ""
                v, w = self.dwa.brake(*velocity)
                return NavCommand(v, w, GOAL_REACHED)
            return self._rotate_towards(self.goal_yaw, yaw, velocity, "turning to the goal's heading")

        # ------------------------------------------------ replanning when the path is blocked
        replanned = False
        if self.local_map.version != self._seen_version:
            self._seen_version = self.local_map.version
            self._path_blocked = self.path_blocked()
        if self._path_blocked and self.t - self._t_last_replan >= p.replan_min_interval:
            if self._replan(pose):
                replanned = True
                self._path_blocked = False
            elif self._t_replan_failing is None:
                self._t_replan_failing = self.t
            elif self.t - self._t_replan_failing > p.planner_patience and self._recovery is None:
                self._start_recovery("the global planner found no way around the sensed obstacles")
        elif not self._path_blocked:
            self._t_replan_failing = None

        # ------------------------------------------------ recovery behaviours
        if self._recovery is not None:
            cmd = self._recover(pose, velocity)
            if cmd is not None:
                return cmd

        # ------------------------------------------------ follow the path with the DWA
        self._track(x, y)
        if self._cross_lanes_at_gaps(pose):
            replanned = True
            self._track(x, y)
        # A robot that stands no farther than its safety margin from an obstacle aims only at points it may
        # drive to in a straight line, margin kept: the DWA asks that of its trajectories. With the radius
        # alone such a robot, stopped just right of a wall's corner, aimed past the corner along a line it
        # was not allowed to drive, and stood there until its recoveries ran out (seed 9080 of the suite).
        # Elsewhere the radius alone: asked everywhere, the margin changed where robots wait, and in one
        # suite run (7050) that put the robot in the way of an obstacle coming out of view.
        r_margin = self.robot.outer_radius_m + p.safety_margin
        tight = self.local_map.clearance([(x, y)], cap_m=r_margin + 1.0)[0] < r_margin + MARGIN_SLACK_M
        sight_margin = p.safety_margin if tight else 0.0
        j_look, j, local_goal = self._local_goal(x, y, sight_margin)
        # facing away from the local goal while (nearly) stopped: turn on the spot first -- a DWA window
        # from rest is too small for a sharp turn, and a curve out of it may not fit between the obstacles
        err = wrap_angle(math.atan2(local_goal[1] - y, local_goal[0] - x) - yaw)
        if (abs(err) > p.rotate_to_path_angle and abs(velocity[0]) < 0.1 and self._can_rotate(pose)
                and math.hypot(local_goal[0] - x, local_goal[1] - y) > 1e-3
                and not self._met_while_turning(pose, err)):
            cmd = self._rotate_towards(yaw + err, yaw, velocity, "turning towards the path")
            return NavCommand(cmd.v, cmd.w, DRIVING, replanned, cmd.reason, local_goal)
        seg = self.path.points[self._i:j_look + 1]
        if j == len(self.path.s) - 1:
            past = self._past_goal(x, y, sight_margin)
            if past is not None:
                local_goal = past
                seg = np.vstack([seg, past])
        moving, transient = self._moving_obstacles()
        exclude = None
        if len(moving):
            # a moving obstacle's cells stay walls for the DWA (a 1-cell-coarse but safe outline of it), except
            # those the robot itself touches: there the prediction alone keeps it away, or it could not move
            g = self.local_map.to_grid([[x, y]])[0]
            cells = np.argwhere(transient)  # distances of the obstacles' few cells, not of every cell
            reach = self.robot.outer_radius_m / self.grid.resolution + 1.0
            near = np.hypot(cells[:, 1] - g[0], cells[:, 0] - g[1]) <= reach
            exclude = np.zeros_like(transient)
            exclude[cells[near, 0], cells[near, 1]] = True
        predicted = self._predicted(moving)
        v_cap = self.blind_speed_limit(pose, transient)
        res = self.dwa.compute(self.local_map, pose, velocity, local_goal, seg, moving=predicted, exclude=exclude,
                               v_cap=v_cap)
        if (res.status == "ok" and abs(res.v) < 0.02 and abs(res.w) < 0.02 and abs(velocity[0]) < 0.05
                and math.hypot(local_goal[0] - x, local_goal[1] - y) > p.xy_goal_tolerance):
            # Eq. (8) prefers standing still away from the goal: from rest the window only reaches a crawl,
            # and for a crawl the Path and Occ terms (which only ever charge for moving) outweigh the Goal
            # gain. This step, score with Heading and Goal alone; the collision test is the same.
            alt = self._unstall.compute(self.local_map, pose, velocity, local_goal, seg, moving=predicted,
                                        exclude=exclude, v_cap=v_cap)
            if alt.status == "ok":
                res = alt
        moving_near = bool(len(predicted)) and np.min(np.hypot(predicted[:, 0, 0] - x, predicted[:, 0, 1] - y)) <= (
            self.dwa.reach + 1.0)
        held = moving_near
        if held and ((abs(res.v) < 0.05 and abs(velocity[0]) < 0.05)
                     or self.t - self._t_anchor > self.HELD_CHECK_S):
            # stopped beside a moving obstacle: held up by it only if, with every moving obstacle left out
            # (predictions and cells), the robot could drive. If not, it is stuck on the static map (say,
            # against a corner) and the watchdog must run, or it would wait there for ever. Asked too of a
            # robot that has not got oscillation_distance away for HELD_CHECK_S, whatever it does now: in
            # suite run 9094 a robot stuck at a wall's corner evaded for a step each time a shuttle passed,
            # every 5.5 s, and each of those steps restarted the 6 s watchdog; it stood there for 370 s
            alone = self._unstall.compute(self.local_map, pose, velocity, local_goal, seg, moving=None,
                                          exclude=transient)
            held = alone.status == "ok" and abs(alone.v) >= 0.02
        if held:
            # waiting for a moving obstacle to pass is not being stuck: the watchdog starts afresh
            self._t_progress = self.t
            self._t_no_traj = None
        # oscillation watchdog (move_base's rule): the timer restarts whenever the robot has moved
        # oscillation_distance from where it last restarted
        if self._anchor is None or math.hypot(x - self._anchor[0], y - self._anchor[1]) >= p.oscillation_distance:
            self._anchor = (x, y)
            self._t_anchor = self._t_progress = self.t
        # real progress along the path (a metre) ends a series of recoveries
        remaining = (self.path.s[-1] - self.path.s[self._i]) + math.hypot(
            x - self.path.points[self._i, 0], y - self.path.points[self._i, 1])
        if remaining < self._remaining_at_plan - 1.0:
            self._recoveries = 0
            self._remaining_at_plan = remaining
        if self._wait_for_moving(pose, moving_near, remaining):
            replanned = True  # the next step follows the way round
        if res.status == "no_trajectory":
            self._t_no_traj = self.t if self._t_no_traj is None else self._t_no_traj
        else:
            self._t_no_traj = None
        if self._t_no_traj is not None and self.t - self._t_no_traj > p.controller_patience:
            self._start_recovery("no valid trajectory")
        elif self.t - self._t_progress > p.oscillation_timeout:
            self._start_recovery("no progress (oscillating or blocked)")
        if self.state == FAILED:
            v, w = self.dwa.brake(*velocity)
            return NavCommand(v, w, FAILED, replanned, self.reason)
        return NavCommand(res.v, res.w, DRIVING, replanned, "", local_goal, res, v_cap)

    #: a robot that has not got oscillation_distance away for this long (s) is held up by a moving obstacle
    #: only if it could drive with the moving obstacles left out, whatever it does now (see step)
    HELD_CHECK_S = 2.0

    #: a turn on the spot is not begun when a moving obstacle would reach the robot before it is done (s
    #: added to the turn's own time)
    TURN_THREAT_S = 0.5

    def _met_while_turning(self, pose, err: float) -> bool:
        """A tracked moving obstacle, going on at its own fitted velocity (along its line, once that is known),
        comes within its radius plus the robot's and the safety margin of the robot while it turns ``err`` rad
        on the spot (plus TURN_THREAT_S). Then the DWA drives instead, and evades: turning on the spot, the
        robot cannot get out of the way (in suite runs 9043 and 9099 an obstacle coming straight at it ran
        into it as it turned towards its path). The prediction's capsules, with their growth and either-way
        ends, were tried for this test first: they reach robots near a lane that are in no danger, and those,
        driving off from rest instead of turning, left their path."""
        moving = self._moving_obstacles()[0]
        if not moving:
            return False
        r = self.robot
        turn = abs(err) / r.max_vel_theta + r.max_vel_theta / r.acc_lim_theta + self.TURN_THREAT_S
        ts = np.linspace(0.0, turn, 16)
        keep = r.outer_radius_m + self.params.safety_margin
        for tr in moving:
            vx, vy = tr.line_velocity  # as the prediction takes it
            d = np.hypot(tr.x + vx * ts - pose[0], tr.y + vy * ts - pose[1])
            if np.any(d < tr.radius + keep):
                return True
        return False

    def blind_speed_limit(self, pose, transient: np.ndarray | None = None) -> float | None:
        """The blind-corner speed limit at ``pose`` (m/s), or None when it is off (``occluded_obstacle_vel``
        0): what the known map and the sensed static obstacles hide (``transient``: the sensed cells of
        moving obstacles, which hide nothing for long)."""
        p, r = self.params, self.robot
        if p.occluded_obstacle_vel <= 0:
            return None
        hides = self.local_map.sensed != 0
        if transient is not None:
            hides &= ~transient
        hides |= self.local_map.static_blocked
        limit, _ = blind_speed_limit(hides, self.local_map.tf, pose, v_max=r.max_vel_x, decel=r.acc_lim_x,
                                     obstacle_vel=p.occluded_obstacle_vel, reaction_time=p.occluded_reaction_time,
                                     clearance=r.outer_radius_m + p.safety_margin + p.occluded_obstacle_radius,
                                     min_vel=p.occluded_min_vel)
        return limit

    # ------------------------------------------------------------------ recovery
    def _start_recovery(self, why: str) -> None:
        if self._recoveries >= self.params.max_recoveries:
            self._fail(f"stuck after {self._recoveries} recoveries ({why})")
            return
        name = _RECOVERIES[self._recoveries % len(_RECOVERIES)]
        self._recoveries += 1
        self._recovery = [name, 0.0, why]  # name, progress (rad turned / m backed), reason
        self._t_no_traj = None

    def _end_recovery(self, pose) -> None:
        self._recovery = None
        self._t_progress = self._t_anchor = self.t  # give the robot a fresh oscillation window
        self._anchor = (pose[0], pose[1])
        self.state = DRIVING

    def _rotate_towards(self, target_yaw: float, yaw: float, velocity, reason: str) -> NavCommand:
        r, T = self.robot, self.params.control_period
        err = wrap_angle(target_yaw - yaw)
        v = max(0.0, velocity[0] - r.acc_lim_x * T) if velocity[0] >= 0 else min(0.0, velocity[0] + r.acc_lim_x * T)
        # the fastest turn that can still stop at the target heading
        w_goal = math.copysign(min(r.max_vel_theta, math.sqrt(2 * r.acc_lim_theta * abs(err))), err)
        w = min(max(w_goal, velocity[1] - r.acc_lim_theta * T), velocity[1] + r.acc_lim_theta * T)
        return NavCommand(v, w, DRIVING, reason=reason)

    def _recover(self, pose, velocity) -> NavCommand | None:
        """The command of the running recovery, or None when it has just finished."""
        name, done, why = self._recovery
        r, T = self.robot, self.params.control_period
        self.state = RECOVERING
        if name in ("clear_and_replan", "clear_all_and_replan"):
            if name == "clear_all_and_replan":
                self.local_map.forget_sensed()
            else:
                self.local_map.forget_sensed(pose[:2], self.params.conservative_reset_dist)
            self._replan(pose)
            self._end_recovery(pose)
            return None
        if name == "rotate":
            if done >= 2 * math.pi or not self._can_rotate(pose):
                self._end_recovery(pose)
                return None
            w = min(r.max_vel_theta / 2, velocity[1] + r.acc_lim_theta * T)
            self._recovery[1] = done + abs(w) * T
            v, _ = self.dwa.brake(velocity[0], 0.0)
            return NavCommand(v, w, RECOVERING, reason=f"recovery: rotate in place ({why})")
        if name == "back_off":
            v = max(r.escape_vel, velocity[0] - r.acc_lim_x * T)
            if done >= self.params.back_off_distance or not self._rear_clear(pose, v):
                self._end_recovery(pose)
                return None
            self._recovery[1] = done + abs(v) * T
            return NavCommand(v, 0.0, RECOVERING, reason=f"recovery: back off ({why})")
        raise AssertionError(name)

    def _can_rotate(self, pose) -> bool:
        """A circular robot can always turn on the spot; a rectangle needs its swept circle free."""
        if self.robot.footprint_m is None:
            return True
        return bool(self.local_map.clearance([pose[:2]])[0] >= self.robot.outer_radius_m)

    def _rear_clear(self, pose, v: float) -> bool:
        """The back-off motion (straight back at ``v`` for the rest of the distance plus the braking
        distance) is free: the same exact test as a DWA trajectory."""
        blocked, dist = self.local_map.arrays()
        dist_m = self.params.back_off_distance + self.robot.stopping_distance(abs(v))
        steps = max(2, int(math.ceil(dist_m / (0.25 * self.grid.resolution))))
        dt = dist_m / abs(v) / steps
        circles = self.dwa.circles_at(blocked, dist, self.local_map.tf, pose)
        return bool(trajectory_free(pose[0], pose[1], pose[2], v, 0.0, dt, steps, circles, blocked, dist,
                                    self.local_map.tf))
