"""Progress watchdog and recovery behaviours (move_base's / nav2's recovery list).

The :class:`ProgressWatchdog` turns "has not moved ``oscillation_distance`` for ``oscillation_timeout``"
(move_base's oscillation rule) and "no valid trajectory for ``controller_patience``" into a reason to
recover. Waiting for a moving obstacle to pass is not being stuck: the navigator tells the watchdog when
the robot is held up (:meth:`ProgressWatchdog.hold`), and its timers start afresh.

The behaviours run in order, one per trouble, ``max_recoveries`` in a row at most before the goal fails
(a metre of real progress along the path resets the count):

1. ``clear_and_replan`` -- forget sensed obstacles farther than ``conservative_reset_dist`` and re-plan;
2. ``rotate`` -- a full turn on the spot (the laser sees all round, which clears stale cells);
3. ``back_off`` -- straight back ``back_off_distance`` at ``escape_vel``, if the way behind is free;
4. ``clear_all_and_replan`` -- forget every sensed obstacle and re-plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

RECOVERIES = ("clear_and_replan", "rotate", "back_off", "clear_all_and_replan")


@dataclass
class Recovery:
    """A recovery behaviour in progress: its name, how far it has got (rad turned or m backed) and why."""

    name: str
    why: str
    done: float = 0.0


class ProgressWatchdog:
    """Watches the robot's progress; says when to recover and which behaviour is next."""

    def __init__(self, oscillation_timeout: float, oscillation_distance: float, controller_patience: float,
                 max_recoveries: int):
        self.oscillation_timeout = oscillation_timeout
        self.oscillation_distance = oscillation_distance
        self.controller_patience = controller_patience
        self.max_recoveries = max_recoveries
        self.reset(0.0)

    def reset(self, t: float, xy=None) -> None:
        """A new goal or a new start after a recovery: fresh timers (and, with ``xy``, a fresh anchor)."""
        self.anchor = None if xy is None else (float(xy[0]), float(xy[1]))
        self.t_progress = t
        self.t_no_traj = None

    def new_goal(self, t: float) -> None:
        self.reset(t)
        self.recoveries = 0
        self.best_remaining = math.inf

    def observe(self, t: float, xy, remaining_m: float, has_trajectory: bool) -> str | None:
        """Record one control step; the reason to recover, or None."""
        x, y = xy
        if self.anchor is None or math.hypot(x - self.anchor[0], y - self.anchor[1]) >= self.oscillation_distance:
            self.anchor = (x, y)
            self.t_progress = t
        if remaining_m < self.best_remaining - 1.0:  # a metre of real progress ends a series of recoveries
            # (along the current path: see new_path; the navigator passes inf along a path known blocked)
            self.recoveries = 0
            self.best_remaining = remaining_m
        if has_trajectory:
            self.t_no_traj = None
        elif self.t_no_traj is None:
            self.t_no_traj = t
        if self.t_no_traj is not None and t - self.t_no_traj > self.controller_patience:
            return "no valid trajectory"
        if t - self.t_progress > self.oscillation_timeout:
            return "no progress (oscillating or blocked)"
        return None

    def new_path(self, length_m: float) -> None:
        """A new global path: progress is counted along it, from its length (a replan that finds a shorter
        way is no progress of the robot's)."""
        self.best_remaining = float(length_m)

    def hold(self, t: float) -> None:
        """The robot is waiting for a moving obstacle: that is not being stuck."""
        self.t_progress = t
        self.t_no_traj = None

    def next_recovery(self, why: str) -> Recovery | None:
        """The next behaviour of the list, or None when ``max_recoveries`` have run without progress."""
        if self.recoveries >= self.max_recoveries:
            return None
        name = RECOVERIES[self.recoveries % len(RECOVERIES)]
        self.recoveries += 1
        self.t_no_traj = None
        return Recovery(name, why)
