"""Run a robot through a :class:`~ibjps.sim.world.World` with the :class:`~ibjps.local.Navigator`.

The loop runs at the controller frequency: scan, let the navigator decide, apply the command to the robot
(within its limits), let the world move its agents on over the control period (:meth:`World.advance`, told
where the robot is and how it moves, so reactive agents can avoid it), and integrate the robot's pose in
sub-steps of at most 2 cm, checking for collision at each (obstacles interpolated between agent steps). A
run ends when the goal is reached, the robot touches an obstacle, the navigator gives up, or time runs out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ibjps.local.navigator import FAILED, GOAL_REACHED, Navigator
from ibjps.local.params import DWAParams
from ibjps.local.robot import FourWheelDiffDrive
from ibjps.sim.world import World

#: outcomes of a run
REACHED, COLLISION, TIMEOUT, ABORTED = "reached", "collision", "timeout", "aborted"


@dataclass(frozen=True, eq=False)
class SimResult:
    """One simulated run. Arrays are per control step; units: s, m, rad, m/s, rad/s."""

    outcome: str
    #: (N,) time, pose, commanded twist, and (N, 4) wheel speeds V_A..V_D of Eq. (7).
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    v: np.ndarray
    w: np.ndarray
    wheels: np.ndarray
    #: global replans after the first plan.
    replans: int
    #: smallest gap between the robot and any obstacle over the run (m; < 0 only in a collision).
    min_clearance_m: float
    #: time at which the goal was reached (None otherwise), s.
    time_to_goal_s: float | None
    travelled_m: float
    #: "static" or "moving" for a collision, else "".
    collision_with: str = ""
    #: for a collision with a moving obstacle: the robot was driving towards it (its fault), or it was
    #: stopped or moving away when the obstacle ran into it.
    robot_at_fault: bool = False
    reason: str = ""
    #: every global path of the run (world metres): the first plan, then each replan.
    paths: tuple = field(default=(), repr=False)
    #: the planner's waypoints (cells) of each of ``paths``, before smoothing.
    waypoints: tuple = field(default=(), repr=False)
    #: the times (s) of the replans.
    replan_times: tuple = ()
    #: per moving obstacle, (N, 2) positions at the times ``t``.
    moving_xy: tuple = field(default=(), repr=False)
    #: unknown static obstacle cells (K, 2).
    unknown_cells: np.ndarray = field(default_factory=lambda: np.empty((0, 2), dtype=np.int64), repr=False)

    @property
    def success(self) -> bool:
        return self.outcome == REACHED

    def summary(self) -> dict:
        """The scalar figures as a JSON-friendly dict."""
        return {"outcome": self.outcome, "success": self.success, "collision_with": self.collision_with,
                "robot_at_fault": self.robot_at_fault, "replans": self.replans,
                "min_clearance_m": round(self.min_clearance_m, 4),
                "time_to_goal_s": None if self.time_to_goal_s is None else round(self.time_to_goal_s, 3),
                "travelled_m": round(self.travelled_m, 3), "duration_s": round(float(self.t[-1]), 3),
                "reason": self.reason}


#: a robot moving towards what it touches faster than this (m/s) ran into it.
AT_FAULT_MPS = 0.05


def _at_fault(world: World, pose, v: float, w: float, t: float, circles=None) -> bool:
    """The robot moved into the moving obstacle it touches: the robot circle nearest the obstacle was
    moving (through v and w) with a velocity component towards the obstacle's nearest point (its surface
    for any shape) beyond :data:`AT_FAULT_MPS`."""
    circles = np.array([[0.0, 0.0, 0.0]]) if circles is None else circles
    near = world.contact(pose, circles, t)
    if near is None:
        return False
    _, _, at, surface = near
    d = np.asarray(surface) - at
    if math.hypot(*d) < 1e-9:  # overlapping already: towards the obstacle's centre instead
        d = world.positions(t)[near[0]] - at
    n = math.hypot(*d) or 1.0
    # velocity of the circle's centre: v along the heading plus w x (offset from the robot's centre)
    ox, oy = at[0] - pose[0], at[1] - pose[1]
    vx = v * math.cos(pose[2]) - w * oy
    vy = v * math.sin(pose[2]) + w * ox
    return (vx * d[0] + vy * d[1]) / n > AT_FAULT_MPS


def command_outcome(cmd, t: float) -> tuple[str, float | None, str] | None:
    """How the navigator's command ``cmd`` at time ``t`` ends a run, as (outcome, time to goal, reason): the goal
    reached (:data:`REACHED` at ``t``) or given up (:data:`ABORTED`, with the navigator's reason); None while it
    drives on. The rule of :func:`simulate` and of :func:`ibjps.integrations.irsim.run_world`."""
    if cmd.state == GOAL_REACHED:
        return REACHED, t, ""
    if cmd.state == FAILED:
        return ABORTED, None, cmd.reason
    return None


def simulate(world: World, start_pose, goal_xy, *, robot: FourWheelDiffDrive | None = None,
             params: DWAParams | None = None, goal_yaw: float | None = None, max_time_s: float = 120.0,
             navigator: Navigator | None = None) -> SimResult:
    """Drive from ``start_pose`` = (x, y, yaw) to ``goal_xy`` in ``world``; the navigator knows only
    ``world.known`` and what the laser shows it."""
    nav = navigator or Navigator(world.known, robot, params)
    robot, params = nav.robot, nav.params
    circles = robot.collision_circles()
    T = params.control_period
    pose = tuple(float(c) for c in start_pose)
    vel = (0.0, 0.0)
    rows = []
    moving = [[] for _ in world.moving]
    min_gap, _ = world.clearance(pose, circles, 0.0)
    outcome, reason, hit_kind, fault, t_goal = TIMEOUT, f"not at the goal after {max_time_s:g} s", "", False, None
    travelled = 0.0
    t = 0.0
    nav.observe(world.scan(pose, t), t=t)
    if not nav.set_goal(goal_xy, pose, goal_yaw, t=t):
        outcome, reason = ABORTED, nav.reason
    replan_times = []
    while outcome == TIMEOUT and t < max_time_s - 1e-9:
        scan = world.scan(pose, t)
        cmd = nav.step(pose, vel, scan=scan, t=t)
        if cmd.replanned:
            replan_times.append(t)
        v, w = robot.clamp(cmd.v, cmd.w)
        # the base obeys its acceleration limits whatever it is told
        v = min(max(v, vel[0] - robot.acc_lim_x * T), vel[0] + robot.acc_lim_x * T)
        w = min(max(w, vel[1] - robot.acc_lim_theta * T), vel[1] + robot.acc_lim_theta * T)
        rows.append((t, *pose, v, w, *robot.wheel_speeds(v, w)))
        for k, xy in enumerate(world.positions(t)):
            moving[k].append(tuple(xy))
        end = command_outcome(cmd, t)
        if end is not None:
            outcome, t_goal, reason = end
            break
        n_sub = max(1, int(math.ceil(max(abs(v) * T, abs(w) * T * robot.outer_radius_m) / 0.02)))
        dt = T / n_sub
        world.advance(t, T, pose, (v * math.cos(pose[2]), v * math.sin(pose[2])), robot.outer_radius_m)
        for _ in range(n_sub):
            new = robot.integrate(pose, v, w, dt)
            travelled += math.hypot(new[0] - pose[0], new[1] - pose[1])
            pose = new
            t += dt
            gap, kind = world.clearance(pose, circles, t)
            min_gap = min(min_gap, gap)
            if gap < 0:
                outcome, hit_kind = COLLISION, kind
                fault = kind == "static" or _at_fault(world, pose, v, w, t, circles)
                reason = f"touched a {kind} obstacle at t = {t:.2f} s"
                break
        vel = (v, w)
    if outcome != REACHED and (not rows or rows[-1][0] < t):
        rows.append((t, *pose, vel[0], vel[1], *robot.wheel_speeds(*vel)))
        for k, xy in enumerate(world.positions(t)):
            moving[k].append(tuple(xy))
    arr = np.array(rows, dtype=float).reshape(-1, 10)
    return SimResult(
        outcome=outcome, t=arr[:, 0], x=arr[:, 1], y=arr[:, 2], yaw=arr[:, 3], v=arr[:, 4], w=arr[:, 5],
        wheels=arr[:, 6:10], replans=max(0, len(nav.history) - 1), min_clearance_m=float(min_gap),
        time_to_goal_s=t_goal, travelled_m=travelled, collision_with=hit_kind, robot_at_fault=fault,
        reason=reason, paths=tuple(p.points for p in nav.history),
        waypoints=tuple(p.waypoints for p in nav.history), replan_times=tuple(replan_times),
        moving_xy=tuple(np.array(m).reshape(-1, 2) for m in moving), unknown_cells=world.unknown_cells)
