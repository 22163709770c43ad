"""The scenario suite: many seeded scenarios of one family (:data:`~ibjps.sim.scenarios.FAMILIES`), our DWA
beside a baseline on the same seeds.

The baseline is the same DWA without the Path term (gamma = 0, like PythonRobotics' DWA, which scores
heading, goal and clearance only). A run is a success when it reaches the goal; a collision is split into
static, moving with the robot at fault (it was driving towards the obstacle) and moving without (the
obstacle ran into a robot that was stopped or moving away).
"""

from __future__ import annotations

import dataclasses
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from ibjps.local.params import DWAParams
from ibjps.local.robot import FourWheelDiffDrive
from ibjps.sim.runner import simulate
from ibjps.sim.scenarios import FAMILIES, scenario_family
from ibjps.sim.scenarios import solvable as arrival

__all__ = ["SuiteRow", "baseline_params", "markdown", "run_one", "run_suite", "summarise"]


@dataclass(frozen=True)
class SuiteRow:
    """One run of the suite (JSON-friendly)."""

    controller: str
    seed: int
    map: str
    unknown_static: int
    moving: int
    outcome: str
    collision_with: str
    robot_at_fault: bool
    replans: int
    min_clearance_m: float
    time_to_goal_s: float | None
    travelled_m: float
    wall_s: float
    #: could an omniscient holonomic robot have reached the goal in time (:mod:`ibjps.sim.oracle`)? None =
    #: not computed. False means no planner can succeed on this scenario; True does not promise one can.
    solvable: bool | None = None
    #: the scenario family, and the omniscient robot's arrival time (s; None when it cannot arrive or was
    #: not computed), to set the time to goal against.
    family: str = "shuttles"
    oracle_time_s: float | None = None


def baseline_params(params: DWAParams | None = None) -> DWAParams:
    """``params`` without the Path term (gamma = 0)."""
    return dataclasses.replace(params or DWAParams(), path_weight=0.0)


def run_one(seed: int, controller: str = "ibjps", robot: FourWheelDiffDrive | None = None,
            params: DWAParams | None = None, moving: bool = True, oracle: bool = False,
            family: str = "shuttles") -> SuiteRow:
    """Run scenario ``seed`` of ``family`` with ``controller`` = "ibjps" (our DWA) or "baseline"; without
    ``moving`` the scenario's moving obstacles are left out (its static ones stay). ``oracle`` also asks
    :func:`~ibjps.sim.oracle.earliest_arrival` whether the scenario can be solved at all (the family's
    scenarios always can with the default robot; asked again for another robot or without ``moving``)."""
    params = params or DWAParams()
    if controller == "baseline":
        params = baseline_params(params)
    elif controller != "ibjps":
        raise ValueError(f"controller must be 'ibjps' or 'baseline', got {controller!r}")
    robot = robot or FourWheelDiffDrive()
    sc = scenario_family(family, seed, v_max=robot.max_vel_x)
    default = FourWheelDiffDrive(), DWAParams()
    same_robot = (robot.outer_radius_m, robot.max_vel_x, params.xy_goal_tolerance) == \
        (default[0].outer_radius_m, default[0].max_vel_x, default[1].xy_goal_tolerance)
    if not moving:
        sc = dataclasses.replace(sc, moving=(), oracle_time_s=None)
    t0 = time.perf_counter()
    r = simulate(sc.world(), sc.start_pose, sc.goal_xy, robot=robot, params=params, max_time_s=sc.max_time_s)
    wall = round(time.perf_counter() - t0, 3)
    t_oracle = sc.oracle_time_s if same_robot else None
    if oracle and t_oracle is None:
        t_oracle = arrival(sc, robot, params)
    solvable = (t_oracle is not None) if oracle else None
    return SuiteRow(controller, seed, sc.grid.name, len(sc.unknown_cells), len(sc.moving), r.outcome,
                    r.collision_with, bool(r.robot_at_fault), r.replans, round(float(r.min_clearance_m), 4),
                    None if r.time_to_goal_s is None else round(float(r.time_to_goal_s), 3),
                    round(float(r.travelled_m), 3), wall, solvable, family,
                    None if t_oracle is None else round(float(t_oracle), 3))


def _run_task(task):
    return run_one(*task)


def run_suite(n: int, seed: int = 0, controllers=("ibjps", "baseline"), workers: int = 1,
              robot: FourWheelDiffDrive | None = None, params: DWAParams | None = None,
              progress=None, moving: bool = True, oracle: bool = False, family: str = "shuttles") -> list[SuiteRow]:
    """Scenarios ``seed .. seed + n - 1`` of ``family``, each with every controller; ``workers`` > 1 uses
    processes. ``progress(done, total)`` is called after each run. ``oracle``: see :func:`run_one`."""
    if family not in FAMILIES:
        raise ValueError(f"unknown scenario family {family!r}; valid: {', '.join(FAMILIES)}")
    if int(n) != n or n < 1:
        raise ValueError(f"the suite needs at least one scenario, got {n!r}")
    # the oracle depends on the scenario, not the controller: asked once per seed, its answer copied below
    tasks = [(s, c, robot, params, moving, oracle and k == 0, family) for s in range(seed, seed + int(n))
             for k, c in enumerate(controllers)]
    rows = []
    if workers <= 1:
        for k, task in enumerate(tasks):
            rows.append(_run_task(task))
            if progress:
                progress(k + 1, len(tasks))
    else:
        with ProcessPoolExecutor(int(workers)) as ex:
            for k, row in enumerate(ex.map(_run_task, tasks, chunksize=1)):
                rows.append(row)
                if progress:
                    progress(k + 1, len(tasks))
    if oracle:
        asked = {r.seed: (r.solvable, r.oracle_time_s) for r in rows if r.solvable is not None}
        rows = [dataclasses.replace(r, solvable=asked[r.seed][0], oracle_time_s=asked[r.seed][1]) for r in rows]
    return rows


def summarise(rows: list[SuiteRow]) -> dict[str, dict]:
    """Per controller: runs, success rate, collisions by kind, timeouts, aborts, time to goal, clearance."""
    out = {}
    for c in dict.fromkeys(r.controller for r in rows):
        rs = [r for r in rows if r.controller == c]
        ok = [r for r in rs if r.outcome == "reached"]
        col = [r for r in rs if r.outcome == "collision"]
        out[c] = {
            "runs": len(rs),
            "success_rate": len(ok) / len(rs),
            "collisions_static": sum(r.collision_with == "static" for r in col),
            "collisions_moving_robot_at_fault": sum(r.collision_with == "moving" and r.robot_at_fault for r in col),
            "collisions_moving_not_at_fault": sum(r.collision_with == "moving" and not r.robot_at_fault
                                                  for r in col),
            "timeouts": sum(r.outcome == "timeout" for r in rs),
            "aborted": sum(r.outcome == "aborted" for r in rs),
            "mean_time_to_goal_s": float(np.mean([r.time_to_goal_s for r in ok])) if ok else math.nan,
            "mean_replans": float(np.mean([r.replans for r in rs])),
            # time to goal against the omniscient robot's, over the successes where it is known
            "mean_time_over_oracle": (float(np.mean([r.time_to_goal_s / r.oracle_time_s for r in ok
                                                     if r.oracle_time_s]))
                                      if any(r.oracle_time_s for r in ok) else math.nan),
            "min_clearance_m_of_successes": float(min(r.min_clearance_m for r in ok)) if ok else math.nan,
            "median_min_clearance_m": float(np.median([r.min_clearance_m for r in rs])),
            "mean_wall_s_per_run": float(np.mean([r.wall_s for r in rs])),
        }
        if all(r.solvable is not None for r in rs):
            solvable = [r for r in rs if r.solvable]
            out[c]["solvable_by_oracle"] = len(solvable)
            out[c]["success_rate_of_solvable"] = (sum(r.outcome == "reached" for r in solvable) / len(solvable)
                                                  if solvable else math.nan)
    return out


def markdown(rows: list[SuiteRow]) -> str:
    """The summary as a Markdown table, controllers side by side."""
    s = summarise(rows)
    names = list(s)
    keys = [("runs", "{:d}"), ("success_rate", "{:.1%}"), ("collisions_static", "{:d}"),
            ("collisions_moving_robot_at_fault", "{:d}"), ("collisions_moving_not_at_fault", "{:d}"),
            ("timeouts", "{:d}"), ("aborted", "{:d}"), ("mean_time_to_goal_s", "{:.1f}"),
            ("mean_time_over_oracle", "{:.2f}"), ("mean_replans", "{:.1f}"), ("median_min_clearance_m", "{:.3f}"),
            ("mean_wall_s_per_run", "{:.1f}")]
    if all("solvable_by_oracle" in s[n] for n in names):
        keys += [("solvable_by_oracle", "{:d}"), ("success_rate_of_solvable", "{:.1%}")]
    lines = ["| metric | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    for k, f in keys:
        lines.append(f"| {k} | " + " | ".join(f.format(s[n][k]) if not (isinstance(s[n][k], float)
                                                                            and math.isnan(s[n][k])) else "-"
                                                 for n in names) + " |")
    return "\n".join(lines)
