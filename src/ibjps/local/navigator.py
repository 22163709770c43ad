"""Navigation: the global planner, the Bezier smoothing and the DWA working together, with replanning and
recovery. The simulator (:mod:`ibjps.sim`), the IR-SIM integration and the ROS node all drive a robot
through this one class, so they behave the same.

The navigator holds no rules of its own about obstacles; it asks its parts in order (nav2-style), each
with one job and a name from the literature:

=========================  ==========================================================  =====================
part                       job                                                         module
=========================  ==========================================================  =====================
local map                  known map + sensed static obstacles (marking, ray clearing)  :mod:`.costmap`
tracker                    clusters -> Hungarian assignment -> IMM of two CV Kalman     :mod:`.tracker`
predictor                  tracks -> positions and growing radii over the horizon       :mod:`.predictor`
global path provider       I-BJPS on the local map, inflated, pruned, smoothed          :mod:`.global_path`
local goal                 farthest visible path point within the lookahead            :mod:`.path_follow`
controller                 DWA, Eq. (8), time-indexed test against the predictions     :mod:`.dwa`
wait or go round           path-velocity decomposition against a detour                 :mod:`.waiting`
watchdog + recoveries      oscillation / patience timers, move_base's recovery list     :mod:`.recovery`
=========================  ==========================================================  =====================

One control step (:meth:`Navigator.step`):

1. **perceive**: hits within the range noise of the known map are that map; the others go to the tracker;
   the hits of tracks that move are left out of the local map where a beam once saw their cell free (the
   predictor stands for them there), the rest are marked, and every beam clears the cells it passed through;
2. **replan** when a sensed static obstacle lies on the path ahead (the paper's real-time re-planning);
3. **recover** if a recovery behaviour is running;
4. **local goal** on the path; a robot (nearly) stopped and facing away from it turns on the spot first,
   if the predicted obstacles leave it the time to;
5. **DWA** against the local map and the predicted obstacles at each step's time;
6. **wait or go round** while moving obstacles hold the robot up; the **watchdog** otherwise.

docs/local-planning.md describes each part and its assumptions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ibjps.grid.gridmap import GridMap
from ibjps.local.costmap import LocalMap, behind_surface, point_segment_distance
from ibjps.local.dwa import MARGIN_SLACK_M, DWAPlanner, DWAResult, trajectory_free
from ibjps.local.global_path import GlobalPath, GlobalPathProvider, resample_polyline
from ibjps.local.occlusion import blind_speed_limit
from ibjps.local.params import DWAParams
from ibjps.local.path_follow import PathFollower
from ibjps.local.predictor import ConstantVelocityPredictor, constant_velocity_capsules
from ibjps.local.recovery import ProgressWatchdog, Recovery
from ibjps.local.robot import FourWheelDiffDrive, wrap_angle
from ibjps.local.tracker import KalmanTracker
from ibjps.local.waiting import go_round, swept_cells, wait_time

__all__ = ["DRIVING", "FAILED", "GOAL_REACHED", "IDLE", "RECOVERING", "GlobalPath", "NavCommand", "Navigator",
           "resample_polyline"]

DRIVING = "driving"
GOAL_REACHED = "goal_reached"
RECOVERING = "recovering"
FAILED = "failed"
IDLE = "idle"


@dataclass(frozen=True)
class NavCommand:
    """What :meth:`Navigator.step` decided: a twist and the navigation state."""

    v: float
    w: float
    #: "driving", "goal_reached", "recovering", "failed" or "idle" (no goal).
    state: str
    #: the global path was re-planned in this step.
    replanned: bool = False
    #: why the goal failed, which recovery is running, or what the robot waits for.
    reason: str = ""
    #: the local goal the DWA aimed at (world metres), if it ran.
    local_goal: tuple[float, float] | None = None
    #: the DWA's decision, if it ran.
    dwa: DWAResult | None = field(default=None, repr=False)
    #: the blind-corner speed limit the DWA ran under (m/s; see :mod:`ibjps.local.occlusion`), if it is on
    #: and the DWA ran.
    speed_limit: float | None = None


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
        p = self.params
        self.dwa = DWAPlanner(self.robot, p)
        # Eq. (8) with Heading and Goal only: see the stall rule in step()
        self._unstall = DWAPlanner(self.robot, replace(p, path_weight=0.0, occdist_weight=0.0))
        self.local_map = LocalMap(grid)
        self.planner = GlobalPathProvider(grid, self.robot, p)
        self.tracker = KalmanTracker(p)
        self.predictor = ConstantVelocityPredictor(p)
        self.watchdog = ProgressWatchdog(p.oscillation_timeout, p.oscillation_distance, p.controller_patience,
                                         p.max_recoveries)
        self.path: GlobalPath | None = None
        self.follower: PathFollower | None = None
        #: every global path planned for the current goal (the first one and the replans), in order.
        self.history: list[GlobalPath] = []
        #: the tracks of the moving obstacles after the last scan (:class:`~ibjps.local.tracker.Track`).
        self.moving: list = []
        self._dynamic_ids: set = set()  # tracks with free-space evidence (see _moving_tracks)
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
        self._accepted = set()  # sensed cells the current path was planned with (they do not trigger)
        self._path_blocked = False
        self._t_last_replan = -math.inf
        self._t_replan_failing = None
        self._seen_version = -1
        self._recovery: Recovery | None = None
        self._xy_latched = False
        self._held_since = None  # when moving obstacles began to hold the robot up
        self._t_weighed = -math.inf  # when waiting was last weighed against going round
        self.watchdog.new_goal(self.t)

    def set_goal(self, goal_xy, pose, goal_yaw: float | None = None, t: float | None = None) -> bool:
        """Plan to ``goal_xy`` (world metres) from ``pose`` = (x, y, yaw); False (``state = "failed"``, see
        ``reason``) when the goal is off the map, blocked or unreachable. ``goal_yaw`` (rad), if given, is
        reached by turning in place at the goal."""
        if t is not None:
            self.t = float(t)
        self.history = []
        self.path = self.follower = None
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
        self.state, self.reason = DRIVING, ""
        if not self._replan(pose):
            why = self.reason
            # only what the laser sees now closes the way (an obstacle in the one doorway, not yet known to
            # move): plan on the known map and let the replans and recoveries deal with those cells on the way
            if not (self.local_map.sensed.any() and self._replan(pose, self.local_map.static_blocked)):
                return self._fail(f"the goal is unreachable from the start ({why})")
            self._accepted = set()
            self._path_blocked = True
        return True

    def cancel(self) -> None:
        """Drop the goal (the next steps brake to a stop)."""
        self.goal = None
        self.path = self.follower = None
        self.state, self.reason = IDLE, ""

    def update_map(self, grid: GridMap, pose=None) -> bool:
        """Replace the static map (sensed obstacles are kept when the shape is unchanged) and, with an
        active goal and ``pose``, re-plan. Returns whether a path exists afterwards."""
        old = self.local_map
        self.local_map = LocalMap(grid)
        self.planner = GlobalPathProvider(grid, self.robot, self.params)
        if old.sensed.shape == self.local_map.sensed.shape:
            self.local_map.sensed[:] = old.sensed
            self.local_map.sensed[self.local_map.static_blocked] = 0
            self.local_map.free_t[:] = old.free_t
        if self.goal is None or pose is None or self.state in (IDLE, GOAL_REACHED, FAILED):
            return self.path is not None
        return self._replan(pose)

    def _fail(self, reason: str) -> bool:
        self.state, self.reason = FAILED, reason
        return False

    # ------------------------------------------------------------------ perception
    def observe(self, scan, t: float | None = None) -> None:
        """Take in a laser scan without a control step (before :meth:`set_goal`, so the first plan knows
        what the laser sees): the same perception as :meth:`step`'s."""
        if t is not None:
            self.t = float(t)
        self._perceive(None, scan, None)

    def _perceive(self, pose, scan, obstacle_xy) -> None:
        """Step 1 of :meth:`step` (see the module doc)."""
        p = self.params
        if scan is not None:
            origin = np.asarray(scan[0], dtype=float).reshape(-1)[:2]
            end = np.asarray(scan[1], dtype=float).reshape(-1, 2)
            hit = np.asarray(scan[2], dtype=bool).reshape(-1)
            if len(hit) != len(end):
                raise ValueError(f"a scan needs one hit flag per beam: {len(end)} beams, {len(hit)} flags")
            hit = hit & np.isfinite(end).all(axis=1)
            # a hit within the range noise of the known map is that map: never a new obstacle or a track
            known = np.zeros(len(end), dtype=bool)
            known[hit] = self.local_map.static_distance(end[hit], cap_m=1.0) <= p.scan_known_match_m
            candidate = hit & ~known & self._on_map(end)
            pts = end[candidate]
            ids = self.tracker.update(pts, self.t, origin=(float(origin[0]), float(origin[1])),
                                      angle_increment=_angle_increment(origin, end))
            # free-space evidence: hits in cells a beam saw empty before (something came into them). A static
            # body's cells lie behind its surface (the point taken is the one the local map marks, the
            # surface tolerance behind the hit) and are never seen empty
            behind = behind_surface(origin, pts, p.scan_surface_tolerance_m)
            g = np.floor(self.local_map.to_grid(behind) + 0.5).astype(np.int64)
            seen_free = np.isfinite(self.local_map.free_t[g[:, 1], g[:, 0]]) if len(pts) else np.zeros(0, bool)
            for tid in np.unique(ids[ids >= 0]):
                mine = ids == tid
                if np.mean(seen_free[mine]) >= p.track_free_evidence_share:
                    self._dynamic_ids.add(int(tid))
            self.moving = self._moving_tracks()
            mark = candidate.copy()
            if self.moving:
                # a moving track's hits are left out of the local map only in cells a beam saw free: the
                # classification alone never takes a cell from the static layer
                on_moving = np.isin(ids, [tr.id for tr in self.moving])
                mark[np.flatnonzero(candidate)[on_moving & seen_free]] = False
            self.local_map.update_scan(origin, end, hit, t=self.t, surface_tolerance_m=p.scan_surface_tolerance_m,
                                       mark=mark)
        else:
            self.moving = self._moving_tracks()
        if obstacle_xy is not None and len(obstacle_xy):
            self.local_map.mark_points(obstacle_xy)
        if self.moving:
            # what a moving obstacle marked before it was known to move is its own: the predictor has it now
            self.local_map.forget_within([(tr.x, tr.y) for tr in self.moving],
                                         [tr.radius + self.grid.resolution for tr in self.moving], seen_free_only=True)

    def _moving_tracks(self) -> list:
        """The moving obstacles, by two independent cues: the tracker's confident speed, and free-space
        evidence -- in some scan, at least ``track_free_evidence_share`` of the track's hits fell in cells the
        laser saw empty before. A static box whose measured centre slides as the robot's view of it changes
        passes the first test now and then, never the second (only a grazed corner's hits fall beside it)."""
        self._dynamic_ids &= {tr.id for tr in self.tracker.tracks()}
        return [tr for tr in self.tracker.moving_tracks() if tr.id in self._dynamic_ids]

    def _on_map(self, xy: np.ndarray) -> np.ndarray:
        g = np.floor(self.local_map.to_grid(xy) + 0.5)
        return (g[:, 0] >= 0) & (g[:, 1] >= 0) & (g[:, 0] < self.grid.width) & (g[:, 1] < self.grid.height)

    # ------------------------------------------------------------------ global planning
    def _replan(self, pose, blocked: np.ndarray | None = None) -> bool:
        """Plan from the robot to the goal on ``blocked`` (default: the local map, whose sensed layer holds
        no moving obstacle); False (``reason`` set) when there is no way."""
        self._t_last_replan = self.t
        result = self.planner.plan(self.local_map.blocked if blocked is None else blocked, pose, self.goal,
                                   self.t)
        if isinstance(result, str):
            self.reason = result
            return False
        self._set_path(result)
        return True

    def _set_path(self, path: GlobalPath) -> None:
        self.path = path
        self.history.append(path)
        lookahead = self.params.lookahead or self.dwa.reach
        self.follower = PathFollower(path, lookahead, self.robot.outer_radius_m)
        self.watchdog.new_path(path.length_m)
        # a pruned path may graze the corner of a sensed cell it was planned around: those cells are known
        # to the plan and must not trigger another replan of the same path
        self._accepted = self._sensed_near_path()
        self._path_blocked = False
        self._t_replan_failing = None
        self._seen_version = self.local_map.version
        self.reason = ""

    def _sensed_near_path(self, start_index: int = 0) -> set:
        """Sensed cells (x, y) closer than the robot's outer radius to the global path from ``start_index``
        on (within ``replan_check_distance`` when that is set)."""
        if self.path is None:
            return set()
        sensed = np.argwhere(self.local_map.sensed != 0)  # (row, col)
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
        for k in range(0, len(ahead), 256):  # exact point-to-square distances, in chunks to bound memory
            a = ahead[k:k + 256]
            dx = np.maximum(np.abs(a[:, None, 0] - sensed[None, :, 1]) - 0.5, 0.0)
            dy = np.maximum(np.abs(a[:, None, 1] - sensed[None, :, 0]) - 0.5, 0.0)
            near |= np.any(np.hypot(dx, dy) < r, axis=0)
        return {(int(c[1]), int(c[0])) for c in sensed[near]}

    def path_blocked(self) -> bool:
        """A newly sensed obstacle (one the path was not planned around) is closer than the robot's radius
        to the global path ahead of the robot."""
        i = 0 if self.follower is None else self.follower.i
        return bool(self._sensed_near_path(i) - self._accepted)

    def _replan_if_blocked(self, pose) -> bool:
        """Step 2 of :meth:`step`: re-plan when a sensed obstacle lies on the path ahead (at most every
        ``replan_min_interval``); a way that stays closed past ``planner_patience`` starts a recovery."""
        p = self.params
        if self.local_map.version != self._seen_version:
            self._seen_version = self.local_map.version
            self._path_blocked = self.path_blocked()
        if not self._path_blocked:
            self._t_replan_failing = None
            return False
        if self.t - self._t_last_replan < p.replan_min_interval:
            return False
        if self._replan(pose):
            return True
        if self._t_replan_failing is None:
            self._t_replan_failing = self.t
        elif self.t - self._t_replan_failing > p.planner_patience and self._recovery is None:
            self._start_recovery("the global planner found no way around the sensed obstacles")
        return False

    # ------------------------------------------------------------------ control step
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
        self._perceive(pose, scan, obstacle_xy)
        if self.state in (IDLE, FAILED, GOAL_REACHED) or self.goal is None or self.path is None:
            v, w = self.dwa.brake(*velocity)
            return NavCommand(v, w, self.state if self.goal is not None else IDLE, reason=self.reason)
        x, y, yaw = pose
        p = self.params

        # goal reached? (the position latches, then the heading)
        if self._xy_latched or math.hypot(x - self.goal[0], y - self.goal[1]) <= p.xy_goal_tolerance:
            self._xy_latched = True
            if self.goal_yaw is None or abs(wrap_angle(self.goal_yaw - yaw)) <= p.yaw_goal_tolerance:
                self.state, self.reason = GOAL_REACHED, ""
                v, w = self.dwa.brake(*velocity)
                return NavCommand(v, w, GOAL_REACHED)
            return self._rotate_towards(self.goal_yaw, yaw, velocity, "turning to the goal's heading")

        replanned = self._replan_if_blocked(pose)
        if self._recovery is not None:
            cmd = self._recover(pose, velocity)
            if cmd is not None:
                return cmd

        # the local goal; a robot standing closer to an obstacle than its margin aims only at points it may
        # drive to in a straight line, margin kept (the DWA asks that of its trajectories)
        self.follower.track(x, y)
        r_margin = self.robot.outer_radius_m + p.safety_margin
        tight = self.local_map.clearance([(x, y)], cap_m=r_margin + 1.0)[0] < r_margin + MARGIN_SLACK_M
        sight_margin = p.safety_margin if tight else 0.0
        seg, local_goal, at_end = self.follower.local_goal(self.local_map, x, y, sight_margin)
        if at_end:
            past = self.follower.past_goal(self.local_map, x, y, self.goal, p.xy_goal_tolerance, sight_margin)
            if past is not None:
                local_goal = past
                seg = np.vstack([seg, past])
        predicted = self.predictor.predict(self.moving, self.dwa.times(), now=self.t)

        # facing away from the local goal while (nearly) stopped: turn on the spot first -- a DWA window from
        # rest is too small for a sharp turn -- if no predicted obstacle reaches the robot before it is done
        err = wrap_angle(math.atan2(local_goal[1] - y, local_goal[0] - x) - yaw)
        if (abs(err) > p.rotate_to_path_angle and abs(velocity[0]) < 0.1 and self._can_rotate(pose)
                and math.hypot(local_goal[0] - x, local_goal[1] - y) > 1e-3 and self._turn_is_safe(pose, err)):
            cmd = self._rotate_towards(yaw + err, yaw, velocity, "turning towards the path")
            # turning on the spot is no progress: a robot that only ever turns is stuck like any other
            why = self.watchdog.observe(self.t, (x, y), math.inf if self._path_blocked else
                                        self.follower.remaining(x, y), True)
            if why is not None:
                self._start_recovery(why)
                if self.state == FAILED:
                    v, w = self.dwa.brake(*velocity)
                    return NavCommand(v, w, FAILED, replanned, self.reason)
            return NavCommand(cmd.v, cmd.w, DRIVING, replanned, cmd.reason, local_goal)

        v_cap = self.blind_speed_limit(pose)
        res = self.dwa.compute(self.local_map, pose, velocity, local_goal, seg, moving=predicted, v_cap=v_cap)
        if (res.status == "ok" and abs(res.v) < 0.02 and abs(res.w) < 0.02 and abs(velocity[0]) < 0.05
                and math.hypot(local_goal[0] - x, local_goal[1] - y) > p.xy_goal_tolerance):
            # Eq. (8) prefers standing still away from the goal: from rest the window only reaches a crawl,
            # and for a crawl the Path and Occ terms (which only ever charge for moving) outweigh the Goal
            # gain. This step, score with Heading and Goal alone; the collision test is the same.
            alt = self._unstall.compute(self.local_map, pose, velocity, local_goal, seg, moving=predicted,
                                        v_cap=v_cap)
            if alt.status == "ok":
                res = alt

        reason = ""
        if self._held(pose, velocity, res, predicted, local_goal, seg):
            self.watchdog.hold(self.t)
            reason = "waiting for a moving obstacle"
            if self._weigh_going_round(pose):
                replanned = True
        else:
            self._held_since = None
        # getting nearer the goal along a path known to be blocked is no progress (it ends in the obstacle)
        remaining = math.inf if self._path_blocked else self.follower.remaining(x, y)
        why = self.watchdog.observe(self.t, (x, y), remaining, res.status != "no_trajectory")
        if why is not None:
            self._start_recovery(why)
        if self.state == FAILED:
            v, w = self.dwa.brake(*velocity)
            return NavCommand(v, w, FAILED, replanned, self.reason)
        return NavCommand(res.v, res.w, DRIVING, replanned, reason, local_goal, res, v_cap)

    # ------------------------------------------------------------------ moving obstacles
    def _turn_is_safe(self, pose, err: float) -> bool:
        """No predicted obstacle comes within reach of the robot standing at ``pose`` while it turns ``err``
        rad on the spot (a turn on the spot is a trajectory too, tested against the same predictions)."""
        if not self.moving:
            return True
        r = self.robot
        turn = abs(err) / r.max_vel_theta + r.max_vel_theta / r.acc_lim_theta
        times = np.linspace(self.params.control_period, turn + self.params.control_period, 12)
        pred = self.predictor.predict(self.moving, times, now=self.t)
        keep = r.outer_radius_m + self.params.safety_margin
        # the robot against each predicted capsule (within radius of segment a-b) at each time
        return all(point_segment_distance(pose[0], pose[1], *cap[:4]) >= cap[4] + keep
                   for cap in pred.reshape(-1, pred.shape[-1]))

    def _held(self, pose, velocity, res: DWAResult, predicted, local_goal, seg) -> bool:
        """Moving obstacles hold the robot up: it is (nearly) stopped or evading, one is near, and with
        every moving obstacle left out the DWA would drive. (If it could not, the robot is stuck on the
        static map, and the watchdog must run.)"""
        if not len(predicted):
            return False
        x, y = pose[0], pose[1]
        centre = 0.5 * (predicted[:, 0, 0:2] + predicted[:, 0, 2:4])
        near = np.min(np.hypot(centre[:, 0] - x, centre[:, 1] - y)) <= self.dwa.reach + 1.0
        slow = (abs(res.v) < 0.05 and abs(velocity[0]) < 0.05) or res.status != "ok"
        if not (near and slow):
            return False
        alone = self._unstall.compute(self.local_map, pose, velocity, local_goal, seg, moving=None)
        return alone.status == "ok" and abs(alone.v) >= 0.02

    def _weigh_going_round(self, pose) -> bool:
        """Step 6 (see :mod:`ibjps.local.waiting`): once held up for ``moving_wait_timeout``, and then every
        ``replan_min_interval``, compare waiting with going round; True when the path was changed."""
        p = self.params
        if self._held_since is None:
            self._held_since = self.t
        if (p.moving_wait_timeout <= 0 or self.t - self._held_since < p.moving_wait_timeout
                or self.t - self._t_weighed < p.replan_min_interval):
            return False
        self._t_weighed = self.t
        x, y = pose[0], pose[1]
        speed = self.robot.max_vel_x
        keep = self.robot.outer_radius_m + p.safety_margin
        times = np.arange(1, int(math.ceil(p.wait_horizon_s / p.control_period)) + 1) * p.control_period
        long = self._mean_prediction(times)
        wait = wait_time(np.vstack([[x, y], self.follower.ahead(self.dwa.reach)]), long, times, keep, speed)
        remaining = self.follower.remaining(x, y)
        if wait <= p.replan_min_interval:
            return False  # the way is about to open: the DWA takes it
        sweep = self._mean_prediction(times[times <= p.detour_horizon_s + 1e-9])
        blocked = self.local_map.blocked | swept_cells(self.grid, sweep)
        if not self.planner.exists(blocked, pose, self.goal):
            return False
        detour = self.planner.plan(blocked, pose, self.goal, self.t)
        if isinstance(detour, str) or not go_round(wait, remaining, detour.length_m, speed):
            return False
        self._set_path(detour)
        self._held_since = None
        return True

    def _mean_prediction(self, times) -> np.ndarray:
        """The moving obstacles' constant-velocity mean positions at ``times`` s from now, each with its own
        radius (no growth: an expected time is weighed, not a safety test)."""
        out = constant_velocity_capsules(self.moving, times, self.params, now=self.t)
        if len(out):
            out[:, :, 2:4] = out[:, :, 0:2]  # the mean: going on at its velocity
            out[:, :, 4] = np.array([tr.radius for tr in self.moving])[:, None]
        return out

    def blind_speed_limit(self, pose) -> float | None:
        """The blind-corner speed limit at ``pose`` (m/s), or None when it is off (``occluded_obstacle_vel``
        0): what the known map and the sensed static obstacles hide."""
        p, r = self.params, self.robot
        if p.occluded_obstacle_vel <= 0:
            return None
        hides = (self.local_map.sensed != 0) | self.local_map.static_blocked
        limit, _ = blind_speed_limit(hides, self.local_map.tf, pose, v_max=r.max_vel_x, decel=r.acc_lim_x,
                                     obstacle_vel=p.occluded_obstacle_vel, reaction_time=p.occluded_reaction_time,
                                     clearance=r.outer_radius_m + p.safety_margin + p.occluded_obstacle_radius,
                                     min_vel=p.occluded_min_vel)
        return limit

    # ------------------------------------------------------------------ recovery
    def _start_recovery(self, why: str) -> None:
        rec = self.watchdog.next_recovery(why)
        if rec is None:
            self._fail(f"stuck after {self.watchdog.recoveries} recoveries ({why})")
            return
        self._recovery = rec

    def _end_recovery(self, pose) -> None:
        self._recovery = None
        self.watchdog.reset(self.t, pose[:2])  # a fresh oscillation window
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
        rec = self._recovery
        r, T = self.robot, self.params.control_period
        self.state = RECOVERING
        if rec.name in ("clear_and_replan", "clear_all_and_replan"):
            if rec.name == "clear_all_and_replan":
                self.local_map.forget_sensed()
            else:
                self.local_map.forget_sensed(pose[:2], self.params.conservative_reset_dist)
            self._replan(pose)
            self._end_recovery(pose)
            return None
        if rec.name == "rotate":
            if rec.done >= 2 * math.pi or not self._can_rotate(pose):
                self._end_recovery(pose)
                return None
            w = min(r.max_vel_theta / 2, velocity[1] + r.acc_lim_theta * T)
            rec.done += abs(w) * T
            v, _ = self.dwa.brake(velocity[0], 0.0)
            return NavCommand(v, w, RECOVERING, reason=f"recovery: rotate in place ({rec.why})")
        if rec.name == "back_off":
            v = max(r.escape_vel, velocity[0] - r.acc_lim_x * T)
            if rec.done >= self.params.back_off_distance or not self._rear_clear(pose, v):
                self._end_recovery(pose)
                return None
            rec.done += abs(v) * T
            return NavCommand(v, 0.0, RECOVERING, reason=f"recovery: back off ({rec.why})")
        raise AssertionError(rec.name)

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


def _angle_increment(origin, end) -> float | None:
    """The angle between neighbouring beams of a scan (rad), from the beams themselves, or None."""
    if len(end) < 3:
        return None
    a = np.unwrap(np.arctan2(end[:, 1] - origin[1], end[:, 0] - origin[0]))
    d = np.abs(np.diff(a))
    d = d[np.isfinite(d) & (d > 1e-9)]
    return float(np.median(d)) if len(d) else None
