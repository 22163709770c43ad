"""The local planner's parameters: one dataclass, ROS-like names, units in the docstrings.

:class:`DWAParams` holds the Dynamic Window Approach and the navigation behaviour around it (goal tolerance,
replanning, recovery); :class:`~ibjps.local.robot.FourWheelDiffDrive` holds the robot. Both are read from
one YAML file (:func:`load_config`) whose keys are the field names; the file with every default and its
documentation is ``ibjps/local/default_params.yaml`` (written by :func:`default_params_yaml`, checked by a
test to match this module).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from ibjps.local.robot import FourWheelDiffDrive


@dataclass(frozen=True)
class DWAParams:
    """Dynamic Window Approach (Eq. 8) and navigation parameters. Field docs give units and meaning."""

    #: how often a velocity command is computed, Hz (move_base ``controller_frequency``); the dynamic
    #: window is what the acceleration limits reach in one period.
    controller_frequency: float = 20.0
    #: prediction horizon of every trajectory, seconds (ROS ``sim_time``).
    sim_time: float = 2.0
    #: integration steps over the horizon (trajectory points checked and scored).
    sim_steps: int = 30
    #: linear velocity samples in the window (ROS ``vx_samples``).
    vx_samples: int = 25
    #: angular velocity samples in the window (ROS ``vth_samples``); vx_samples x vth_samples >= 1000.
    vth_samples: int = 41
    #: target linear speeds of the ramp samples, trajectories that keep accelerating at the limits over the
    #: horizon (from min_vel_x to max_vel_x); 0 = the classic constant-twist DWA only.
    ramp_vx_samples: int = 6
    #: target angular speeds of the ramp samples (from -max_vel_theta to max_vel_theta); 0 = none.
    ramp_vth_samples: int = 9
    #: alpha of Eq. (8): weight of Heading, the angle between the trajectory's final yaw and the direction to
    #: the local goal, normalised by pi.
    heading_weight: float = 0.3
    #: beta of Eq. (8): weight of Goal, the distance from the trajectory end to the local goal, normalised by
    #: the reach ``max_vel_x * sim_time``.
    goal_weight: float = 1.0
    #: gamma of Eq. (8): weight of Path, the distance from the trajectory end to the global path, normalised
    #: by the reach ``max_vel_x * sim_time``. 0 gives the classic DWA without a path term.
    path_weight: float = 0.6
    #: sigma of Eq. (8): weight of Occ, ``(occ_range - min(c, occ_range)) / occ_range`` for the trajectory's
    #: smallest gap c between the robot's collision circles (radius plus safety margin) and an obstacle (0 when
    #: c >= occ_range, 1 at contact); trajectories that would touch are discarded, never scored.
    occdist_weight: float = 0.1
    #: tau of Eq. (8), the overall scale of G; it does not change which trajectory is chosen.
    tau: float = 1.0
    #: when every trajectory meets a predicted moving obstacle (evading), each second by which a trajectory
    #: puts off its first predicted meeting (time to collision) is worth this many metres of predicted gap, m/s.
    evade_ttc_weight: float = 1.0
    #: clearance beyond which an obstacle no longer costs anything (the Occ term), metres.
    occ_range: float = 0.5
    #: turning allowance of a predicted moving obstacle, as a fraction of its speed per second of prediction:
    #: its predicted radius grows by ``moving_uncertainty * speed * t`` at ``t`` s ahead, on top of the growth
    #: from its velocity's covariance (``predict_sigma``), because a person may turn aside whatever the
    #: constant-velocity model says (see ``ibjps.local.predictor``).
    moving_uncertainty: float = 0.15
    #: gap the robot keeps from every obstacle on top of its radius, metres: a trajectory coming closer is
    #: discarded (and the global path is pruned with radius + margin, up to half a cell).
    safety_margin: float = 0.05
    #: speed an obstacle hidden from the laser (round a corner) is assumed to come into view at, m/s: the
    #: robot drives no faster than lets it stop before such an obstacle reaches it (the blind-corner limit
    #: of ``ibjps.local.occlusion``); 0 = no limit (the default: on the suite's cluttered maps the limit cost
    #: more runs in timeouts than it saved from collisions, measured with the earlier navigator, see
    #: docs/changelog.md). 1.5 is the cautious
    #: setting for a robot among people.
    occluded_obstacle_vel: float = 0.0
    #: radius assumed for such an obstacle, metres.
    occluded_obstacle_radius: float = 0.3
    #: time from an obstacle coming into view to the robot braking, s (the tracker needs a few scans).
    occluded_reaction_time: float = 0.2
    #: the blind-corner limit never asks for less than this forward speed, m/s (without a floor the robot would
    #: stop in every doorway; at 0.3 m/s it stops within 0.1 m).
    occluded_min_vel: float = 0.3
    #: distance along the global path from the robot to the local goal, metres; 0 = ``max_vel_x * sim_time``.
    lookahead: float = 0.0
    #: when (nearly) stopped and facing more than this away from the path ahead, turn on the spot first, rad.
    rotate_to_path_angle: float = 1.0
    #: the goal is reached when the robot's centre is this close, metres (ROS ``xy_goal_tolerance``).
    xy_goal_tolerance: float = 0.3
    #: heading tolerance at the goal, rad (ROS ``yaw_goal_tolerance``); only used when a goal yaw is given.
    yaw_goal_tolerance: float = 0.2
    #: if the robot has not moved ``oscillation_distance`` within this time it is stuck and recovers, s.
    oscillation_timeout: float = 6.0
    #: how far the robot must move to restart the oscillation timer, metres (ROS ``oscillation_reset_dist``).
    oscillation_distance: float = 0.3
    #: how long "no valid trajectory" is tolerated before recovering, s (move_base ``controller_patience``).
    controller_patience: float = 2.0
    #: how long a failing global replan is retried before a recovery behaviour starts, s (move_base
    #: ``planner_patience``).
    planner_patience: float = 5.0
    #: least time between two replans triggered by a blocked path, s (a moving obstacle crossing the path
    #: would otherwise trigger one per control step).
    replan_min_interval: float = 1.0
    #: how long moving obstacles hold the robot up before it weighs waiting against going round them
    #: (``ibjps.local.waiting``), s; then again every ``replan_min_interval``. 0 = always wait.
    moving_wait_timeout: float = 3.0
    #: how far ahead the wait is predicted: the robot waits only for a way that opens, by the moving
    #: obstacles' constant-velocity prediction, within this time, s.
    wait_horizon_s: float = 10.0
    #: a way round keeps off where the moving obstacles are predicted to be over this time, s.
    detour_horizon_s: float = 3.0
    #: how far ahead along the global path a newly sensed obstacle triggers a replan, metres; 0 = all of it.
    replan_check_distance: float = 0.0
    #: global planner for the first plan and every replan (any of ``ibjps.algorithm_names()``).
    global_planner: str = "ibjps"
    #: recoveries (replan, rotate in place, back off, clear sensed obstacles) before a goal is aborted.
    max_recoveries: int = 4
    #: distance of the back-off recovery, metres.
    back_off_distance: float = 0.3
    #: sensed obstacles farther than this from the robot are forgotten by the clearing recovery, metres
    #: (move_base ``conservative_reset_dist``).
    conservative_reset_dist: float = 3.0

    # --- the laser (ibjps.local.costmap, ibjps.local.navigator) ---
    #: a laser hit lies on a surface give or take this (about 4 standard deviations of the range noise),
    #: metres: the cell marked is this far behind the hit, and a beam clears only the cells it left this far
    #: before its end.
    scan_surface_tolerance_m: float = 0.08
    #: a hit this close to a cell of the known map is that map, never a new obstacle or a track, metres (the
    #: range noise plus how far the map's cells may lie off the true surface).
    scan_known_match_m: float = 0.1

    # --- tracker and predictor of moving obstacles (ibjps.local.tracker, ibjps.local.predictor) ---
    #: laser hits closer than this are one cluster (single linkage), metres.
    track_cluster_link_m: float = 0.3
    #: ... and never closer than this many beam spacings (range x angular resolution) at the hits' range, so
    #: a body far away, or with a missing return, is not split into pieces.
    track_cluster_beam_gaps: float = 2.5
    #: a cluster of fewer hits is noise, not an obstacle.
    track_min_points: int = 3
    #: a cluster wider than this (radius of the smallest circle round its hits) is structure (a wall), not a
    #: body whose centre can be seen: its track is never moving, metres.
    track_max_radius_m: float = 1.0
    #: standard deviation of a measured body centre per axis, metres (range noise and viewpoint); the edge
    #: resolution (hit spacing on the body) is added to it.
    track_meas_noise_m: float = 0.05
    #: standard deviation of each velocity component of a new track, m/s (how fast an unseen obstacle may be).
    track_init_speed_sigma: float = 1.5
    #: white-noise acceleration spectral density of the steady-motion model (constant velocity, Kalman
    #: filter), m^2/s^3: small, so that a speed is known well enough to tell moving from not.
    track_accel_noise: float = 0.05
    #: ... and of the manoeuvre model (turning, starting, stopping), m^2/s^3.
    track_manoeuvre_noise: float = 3.0
    #: how often a track switches between steady motion and manoeuvre (the interacting-multiple-model
    #: filter's Markov chain), per second.
    track_manoeuvre_rate: float = 0.5
    #: association gate: largest squared Mahalanobis distance of a cluster from a track's predicted
    #: position (chi-square, 2 degrees of freedom; 13.8 keeps 99.9 % of true matches).
    track_gate_chi2: float = 13.8
    #: a track is confirmed after this many updates (a new track that misses a scan before that is dropped).
    track_confirm_hits: int = 3
    #: a confirmed track not seen for this long is deleted, s.
    track_max_unseen_s: float = 1.0
    #: a confirmed track whose speed is confidently above this is moving, m/s.
    track_moving_speed: float = 0.2
    #: "confidently": the speed less this many standard deviations of it (from the filter's covariance).
    track_moving_sigma: float = 2.0
    #: a moving track stays moving this long after its speed last was confidently above the threshold, s
    #: (a person who stops in a doorway is still a person).
    track_moving_hold_s: float = 4.0
    #: ... and the navigator takes a track for moving only once, in some scan, at least this share of its hits
    #: fell in cells the laser saw empty before (free-space evidence: something came into them).
    track_free_evidence_share: float = 0.5
    #: a track's body radius is the largest cluster radius over this last stretch of time, s.
    track_radius_window_s: float = 5.0
    #: added to that body radius for the track's radius, metres.
    track_radius_margin_m: float = 0.05
    #: the predicted radius grows by this many standard deviations of the predicted position, whose
    #: covariance the constant-velocity model propagates.
    predict_sigma: float = 2.0
    #: a moving obstacle may stop or turn back at any moment: its speed along its line of motion is taken to be
    #: anywhere from its tracked speed down to minus this fraction of it, so its predicted capsule runs from the
    #: constant-velocity position back to where it would be coming back (0 = it may stop; 1 = it may turn
    #: back at once, at full speed).
    predict_reversal: float = 0.0
    #: the predicted radius grows by at most this much (covariance and turning allowance), metres.
    predict_max_growth_m: float = 1.0

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "global_planner":
                from ibjps.search.presets import algorithm_names
                if value not in algorithm_names():
                    raise ValueError(f"global_planner must be one of {', '.join(algorithm_names())}, got {value!r}")
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"DWA parameter {f.name} must be a finite number, got {value!r}")
            if f.type in ("int", int) and int(value) != value:
                raise ValueError(f"DWA parameter {f.name} must be an integer, got {value!r}")
        for name in ("controller_frequency", "sim_time", "occ_range", "xy_goal_tolerance", "yaw_goal_tolerance",
                     "oscillation_timeout", "oscillation_distance", "controller_patience", "back_off_distance"):
            if getattr(self, name) <= 0:
                raise ValueError(f"DWA parameter {name} must be positive, got {getattr(self, name)!r}")
        for name in ("sim_steps", "vx_samples", "vth_samples"):
            if getattr(self, name) < 2:
                raise ValueError(f"DWA parameter {name} must be at least 2, got {getattr(self, name)!r}")
        for name in ("ramp_vx_samples", "ramp_vth_samples"):
            if getattr(self, name) == 1:
                raise ValueError(f"DWA parameter {name} must be 0 (no ramp samples) or at least 2, got 1")
        for name in ("heading_weight", "goal_weight", "path_weight", "occdist_weight", "tau", "lookahead",
                     "planner_patience", "replan_min_interval", "replan_check_distance", "max_recoveries",
                     "moving_wait_timeout", "wait_horizon_s", "detour_horizon_s", "scan_surface_tolerance_m",
                     "scan_known_match_m", "track_free_evidence_share", "predict_reversal",
                     "evade_ttc_weight",
                     "rotate_to_path_angle", "safety_margin", "moving_uncertainty", "ramp_vx_samples",
                     "ramp_vth_samples",
                     "conservative_reset_dist", "occluded_obstacle_vel", "occluded_obstacle_radius",
                     "occluded_reaction_time", "occluded_min_vel"):
            if getattr(self, name) < 0:
                raise ValueError(f"DWA parameter {name} must be >= 0, got {getattr(self, name)!r}")
        # tracker and predictor
        for name in ("track_cluster_link_m", "track_max_radius_m", "track_meas_noise_m", "track_init_speed_sigma",
                     "track_accel_noise", "track_manoeuvre_noise", "track_manoeuvre_rate", "track_gate_chi2",
                     "track_max_unseen_s", "track_confirm_hits", "track_min_points"):
            if getattr(self, name) <= 0:
                raise ValueError(f"DWA parameter {name} must be positive, got {getattr(self, name)!r}")
        for name in ("track_cluster_beam_gaps", "track_moving_speed", "track_moving_sigma", "track_moving_hold_s",
                     "track_radius_window_s", "track_radius_margin_m", "predict_sigma", "predict_max_growth_m"):
            if getattr(self, name) < 0:
                raise ValueError(f"DWA parameter {name} must be >= 0, got {getattr(self, name)!r}")

    @property
    def control_period(self) -> float:
        """1 / controller_frequency, seconds."""
        return 1.0 / self.controller_frequency


_ROBOT_KEYS = {f.name for f in dataclasses.fields(FourWheelDiffDrive)}
_DWA_KEYS = {f.name for f in dataclasses.fields(DWAParams)}


def config_from_dict(doc: dict | None, source: str = "parameters") -> tuple[FourWheelDiffDrive, DWAParams]:
    """``(robot, params)`` from a flat mapping of parameter names (unknown names are an error, so a typo
    is not silently ignored). A ``robot:`` / ``dwa:`` sub-mapping is accepted too."""
    doc = dict(doc or {})
    flat = {}
    for key, value in doc.items():
        if key in ("robot", "dwa") and isinstance(value, dict):
            flat.update(value)
        else:
            flat[key] = value
    unknown = sorted(set(flat) - _ROBOT_KEYS - _DWA_KEYS)
    if unknown:
        raise ValueError(f"{source}: unknown parameter(s) {', '.join(unknown)} "
                         f"(see ibjps/local/default_params.yaml for the names)")
    robot_kw = {k: v for k, v in flat.items() if k in _ROBOT_KEYS}
    if robot_kw.get("footprint_m") is not None:
        robot_kw["footprint_m"] = tuple(robot_kw["footprint_m"])
    try:
        return (FourWheelDiffDrive(**robot_kw),
                DWAParams(**{k: v for k, v in flat.items() if k in _DWA_KEYS}))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{source}: {exc}") from None


def load_config(path=None) -> tuple[FourWheelDiffDrive, DWAParams]:
    """``(robot, params)`` from a YAML file of parameter names (defaults for the names it leaves out);
    the defaults alone without ``path``."""
    if path is None:
        return FourWheelDiffDrive(), DWAParams()
    import yaml

    path = Path(path)
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
        raise ValueError(f"{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None
    if doc is not None and not isinstance(doc, dict):
        raise ValueError(f"{path}: expected a mapping of parameter names to values")
    return config_from_dict(doc, str(path))


def _field_docs(cls) -> dict[str, str]:
    """The ``#:`` comment above each field of ``cls`` (the one place the parameters are documented)."""
    import inspect

    docs, pending = {}, []
    for line in inspect.getsource(cls).splitlines():
        s = line.strip()
        if s.startswith("#:"):
            pending.append(s[2:].strip())
        elif ":" in s and pending and not s.startswith(("def ", "@", "\"")):
            docs[s.split(":", 1)[0].strip()] = " ".join(pending)
            pending = []
        elif not s.startswith("#"):
            pending = []
    return docs


def default_params_yaml() -> str:
    """The YAML text of every parameter with its default and documentation (``default_params.yaml``)."""
    import textwrap

    def fmt(v):
        if v is None:
            return "null"
        if isinstance(v, tuple):
            return "[" + ", ".join(fmt(x) for x in v) + "]"
        if isinstance(v, str):
            return v
        return repr(v)

    out = ["# ibjps local planner parameters: every name, its default, unit and meaning.",
           "# Generated from ibjps/local/robot.py and ibjps/local/params.py (python -m ibjps.local.params).",
           "# Pass a file with any subset of these keys to `ibjps simulate --params FILE` or `ibjps ros`."]
    for title, cls in (("robot (FourWheelDiffDrive)", FourWheelDiffDrive), ("DWA and navigation (DWAParams)",
                                                                             DWAParams)):
        out += ["", f"# --- {title}"]
        docs = _field_docs(cls)
        default = cls()
        for f in dataclasses.fields(cls):
            for line in textwrap.wrap(docs.get(f.name, ""), 110):
                out.append(f"# {line}")
            out.append(f"{f.name}: {fmt(getattr(default, f.name))}")
    return "\n".join(out) + "\n"


DEFAULT_PARAMS_FILE = Path(__file__).with_name("default_params.yaml")

if __name__ == "__main__":
    DEFAULT_PARAMS_FILE.write_text(default_params_yaml(), encoding="utf-8")
    print(f"wrote {DEFAULT_PARAMS_FILE}")
