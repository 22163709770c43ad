"""The local planner's parameters, each declared once as data: name, type, unit, default, range, meaning.

:class:`DWAParams` holds the Dynamic Window Approach and the navigation behaviour around it (goal tolerance,
replanning, recovery); :class:`~ibjps.local.robot.FourWheelDiffDrive` holds the robot. Every field is
declared with :func:`~ibjps.local.paramspec.param` (unit, allowed values, description), and
:func:`parameter_table` reads them back as :class:`~ibjps.local.paramspec.ParamSpec` rows: the one source of
the checks in ``__post_init__``, of ``ibjps/local/default_params.yaml`` (:func:`default_params_yaml`, checked
by a test to match), of ``ibjps params`` and of ``docs/parameters.md``. Both classes are read from one YAML
file (:func:`load_config`) whose keys are the field names.

``python -m ibjps.local.params`` rewrites ``default_params.yaml``; ``ibjps params --write`` rewrites it and
``docs/parameters.md`` (which also lists the ROS node's own parameters, a layer above this one).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from ibjps.local.paramspec import ParamSpec, check_fields, param, params_yaml, specs
from ibjps.local.robot import FourWheelDiffDrive
from ibjps.search.presets import algorithm_names

__all__ = ["DEFAULT_PARAMS_FILE", "GROUP_TITLES", "DWAParams", "ParamSpec", "config_from_dict",
           "default_params_yaml", "load_config", "parameter_table"]


@dataclass(frozen=True)
class DWAParams:
    """Dynamic Window Approach (Eq. 8) and navigation parameters (units, ranges and meaning: each field's
    :func:`~ibjps.local.paramspec.param`, listed by :func:`parameter_table`)."""

    controller_frequency: float = param(
        20.0, unit="Hz", gt=0,
        doc="how often a velocity command is computed, Hz (move_base ``controller_frequency``); the dynamic window is "
            "what the acceleration limits reach in one period.")
    sim_time: float = param(
        2.0, unit="s", gt=0,
        doc="prediction horizon of every trajectory, seconds (ROS ``sim_time``).")
    sim_steps: int = param(
        30, unit="1", ge=2,
        doc="integration steps over the horizon (trajectory points checked and scored).")
    vx_samples: int = param(25, unit="1", ge=2, doc="linear velocity samples in the window (ROS ``vx_samples``).")
    vth_samples: int = param(
        41, unit="1", ge=2,
        doc="angular velocity samples in the window (ROS ``vth_samples``); vx_samples x vth_samples >= 1000.")
    ramp_vx_samples: int = param(
        6, unit="1", ge=2, or_zero=True,
        doc="target linear speeds of the ramp samples, trajectories that keep accelerating at the limits over the "
            "horizon (from min_vel_x to max_vel_x); 0 = the classic constant-twist DWA only.")
    ramp_vth_samples: int = param(
        9, unit="1", ge=2, or_zero=True,
        doc="target angular speeds of the ramp samples (from -max_vel_theta to max_vel_theta); 0 = none.")
    heading_weight: float = param(
        0.3, unit="1", ge=0,
        doc="alpha of Eq. (8): weight of Heading, the angle between the trajectory's final yaw and the direction to "
            "the local goal, normalised by pi.")
    goal_weight: float = param(
        1.0, unit="1", ge=0,
        doc="beta of Eq. (8): weight of Goal, the distance from the trajectory end to the local goal, normalised by "
            "the reach ``max_vel_x * sim_time``.")
    path_weight: float = param(
        0.6, unit="1", ge=0,
        doc="gamma of Eq. (8): weight of Path, the distance from the trajectory end to the global path, normalised by "
            "the reach ``max_vel_x * sim_time``. 0 gives the classic DWA without a path term.")
    occdist_weight: float = param(
        0.1, unit="1", ge=0,
        doc="sigma of Eq. (8): weight of Occ, ``(occ_range - min(c, occ_range)) / occ_range`` for the trajectory's "
            "smallest gap c between the robot's collision circles (radius plus safety margin) and an obstacle (0 when "
            "c >= occ_range, 1 at contact); trajectories that would touch are discarded, never scored.")
    tau: float = param(
        1.0, unit="1", ge=0,
        doc="tau of Eq. (8), the overall scale of G; it does not change which trajectory is chosen.")
    evade_ttc_weight: float = param(
        1.0, unit="m/s", ge=0,
        doc="when every trajectory meets a predicted moving obstacle (evading), each second by which a trajectory puts"
            " off its first predicted meeting (time to collision) is worth this many metres of predicted gap, m/s.")
    occ_range: float = param(
        0.5, unit="m", gt=0,
        doc="clearance beyond which an obstacle no longer costs anything (the Occ term), metres.")
    moving_uncertainty: float = param(
        0.15, unit="1", ge=0,
        doc="turning allowance of a predicted moving obstacle, as a fraction of its speed per second of prediction: "
            "its predicted radius grows by ``moving_uncertainty * speed * t`` at ``t`` s ahead, on top of the growth "
            "from its velocity's covariance (``predict_sigma``), because a person may turn aside whatever the "
            "constant-velocity model says (see ``ibjps.local.predictor``).")
    safety_margin: float = param(
        0.05, unit="m", ge=0,
        doc="gap the robot keeps from every obstacle on top of its radius, metres: a trajectory coming closer is "
            "discarded (and the global path is pruned with radius + margin, up to half a cell).")
    occluded_obstacle_vel: float = param(
        0.0, unit="m/s", ge=0,
        doc="speed an obstacle hidden from the laser (round a corner) is assumed to come into view at, m/s: the robot "
            "drives no faster than lets it stop before such an obstacle reaches it (the blind-corner limit of "
            "``ibjps.local.occlusion``); 0 = no limit (the default: on the suite's cluttered maps the limit cost more "
            "runs in timeouts than it saved from collisions, measured with the earlier navigator, see "
            "docs/changelog.md). 1.5 is the cautious setting for a robot among people.")
    occluded_obstacle_radius: float = param(0.3, unit="m", ge=0, doc="radius assumed for such an obstacle, metres.")
    occluded_reaction_time: float = param(
        0.2, unit="s", ge=0,
        doc="time from an obstacle coming into view to the robot braking, s (the tracker needs a few scans).")
    occluded_min_vel: float = param(
        0.3, unit="m/s", ge=0,
        doc="the blind-corner limit never asks for less than this forward speed, m/s (without a floor the robot would "
            "stop in every doorway; at 0.3 m/s it stops within 0.1 m).")
    lookahead: float = param(
        0.0, unit="m", ge=0,
        doc="distance along the global path from the robot to the local goal, metres; 0 = ``max_vel_x * sim_time``.")
    rotate_to_path_angle: float = param(
        1.0, unit="rad", ge=0,
        doc="when (nearly) stopped and facing more than this away from the path ahead, turn on the spot first, rad.")
    xy_goal_tolerance: float = param(
        0.3, unit="m", gt=0,
        doc="the goal is reached when the robot's centre is this close, metres (ROS ``xy_goal_tolerance``).")
    yaw_goal_tolerance: float = param(
        0.2, unit="rad", gt=0,
        doc="heading tolerance at the goal, rad (ROS ``yaw_goal_tolerance``); only used when a goal yaw is given.")
    oscillation_timeout: float = param(
        6.0, unit="s", gt=0,
        doc="if the robot has not moved ``oscillation_distance`` within this time it is stuck and recovers, s.")
    oscillation_distance: float = param(
        0.3, unit="m", gt=0,
        doc="how far the robot must move to restart the oscillation timer, metres (ROS ``oscillation_reset_dist``).")
    controller_patience: float = param(
        2.0, unit="s", gt=0,
        doc='how long "no valid trajectory" is tolerated before recovering, s (move_base ``controller_patience``).')
    planner_patience: float = param(
        5.0, unit="s", ge=0,
        doc="how long a failing global replan is retried before a recovery behaviour starts, s (move_base "
            "``planner_patience``).")
    replan_min_interval: float = param(
        1.0, unit="s", ge=0,
        doc="least time between two replans triggered by a blocked path, s (a moving obstacle crossing the path would "
            "otherwise trigger one per control step).")
    moving_wait_timeout: float = param(
        3.0, unit="s", ge=0,
        doc="how long moving obstacles hold the robot up before it weighs waiting against going round them "
            "(``ibjps.local.waiting``), s; then again every ``replan_min_interval``. 0 = always wait.")
    wait_horizon_s: float = param(
        10.0, unit="s", ge=0,
        doc="how far ahead the wait is predicted: the robot waits only for a way that opens, by the moving obstacles' "
            "constant-velocity prediction, within this time, s.")
    detour_horizon_s: float = param(
        3.0, unit="s", ge=0,
        doc="a way round keeps off where the moving obstacles are predicted to be over this time, s.")
    replan_check_distance: float = param(
        0.0, unit="m", ge=0,
        doc="how far ahead along the global path a newly sensed obstacle triggers a replan, metres; 0 = all of it.")
    global_planner: str = param(
        "ibjps", unit="", choices=algorithm_names(),
        doc="global planner for the first plan and every replan (any of ``ibjps.algorithm_names()``).")
    max_recoveries: int = param(
        4, unit="1", ge=0,
        doc="recoveries (replan, rotate in place, back off, clear sensed obstacles) before a goal is aborted.")
    back_off_distance: float = param(0.3, unit="m", gt=0, doc="distance of the back-off recovery, metres.")
    conservative_reset_dist: float = param(
        3.0, unit="m", ge=0,
        doc="sensed obstacles farther than this from the robot are forgotten by the clearing recovery, metres "
            "(move_base ``conservative_reset_dist``).")

    # --- the laser (ibjps.local.costmap, ibjps.local.navigator) ---
    scan_surface_tolerance_m: float = param(
        0.08, unit="m", ge=0,
        doc="a laser hit lies on a surface give or take this (about 4 standard deviations of the range noise), metres:"
            " the cell marked is this far behind the hit, and a beam clears only the cells it left this far before its"
            " end.")
    scan_known_match_m: float = param(
        0.1, unit="m", ge=0,
        doc="a hit this close to a cell of the known map is that map, never a new obstacle or a track, metres (the "
            "range noise plus how far the map's cells may lie off the true surface).")

    # --- tracker and predictor of moving obstacles (ibjps.local.tracker, ibjps.local.predictor) ---
    track_cluster_link_m: float = param(
        0.3, unit="m", gt=0,
        doc="laser hits closer than this are one cluster (single linkage), metres.")
    track_cluster_beam_gaps: float = param(
        2.5, unit="1", ge=0,
        doc="... and never closer than this many beam spacings (range x angular resolution) at the hits' range, so a "
            "body far away, or with a missing return, is not split into pieces.")
    track_min_points: int = param(3, unit="1", gt=0, doc="a cluster of fewer hits is noise, not an obstacle.")
    track_max_radius_m: float = param(
        1.0, unit="m", gt=0,
        doc="a cluster wider than this (radius of the smallest circle round its hits) is structure (a wall), not a "
            "body whose centre can be seen: its track is never moving, metres.")
    track_meas_noise_m: float = param(
        0.05, unit="m", gt=0,
        doc="standard deviation of a measured body centre per axis, metres (range noise and viewpoint); the edge "
            "resolution (hit spacing on the body) is added to it.")
    track_init_speed_sigma: float = param(
        1.5, unit="m/s", gt=0,
        doc="standard deviation of each velocity component of a new track, m/s (how fast an unseen obstacle may be).")
    track_accel_noise: float = param(
        0.05, unit="m^2/s^3", gt=0,
        doc="white-noise acceleration spectral density of the steady-motion model (constant velocity, Kalman filter), "
            "m^2/s^3: small, so that a speed is known well enough to tell moving from not.")
    track_manoeuvre_noise: float = param(
        3.0, unit="m^2/s^3", gt=0,
        doc="... and of the manoeuvre model (turning, starting, stopping), m^2/s^3.")
    track_manoeuvre_rate: float = param(
        0.5, unit="1/s", gt=0,
        doc="how often a track switches between steady motion and manoeuvre (the interacting-multiple-model filter's "
            "Markov chain), per second.")
    track_gate_chi2: float = param(
        13.8, unit="1", gt=0,
        doc="association gate: largest squared Mahalanobis distance of a cluster from a track's predicted position "
            "(chi-square, 2 degrees of freedom; 13.8 keeps 99.9 % of true matches).")
    track_confirm_hits: int = param(
        3, unit="1", gt=0,
        doc="a track is confirmed after this many updates (a new track that misses a scan before that is dropped).")
    track_max_unseen_s: float = param(
        1.0, unit="s", gt=0,
        doc="a confirmed track not seen for this long is deleted, s.")
    track_moving_speed: float = param(
        0.2, unit="m/s", ge=0,
        doc="a confirmed track whose speed is confidently above this is moving, m/s.")
    track_moving_sigma: float = param(
        2.0, unit="1", ge=0,
        doc="\"confidently\": the speed less this many standard deviations of it (from the filter's covariance).")
    track_moving_hold_s: float = param(
        4.0, unit="s", ge=0,
        doc="a moving track stays moving this long after its speed last was confidently above the threshold, s (a "
            "person who stops in a doorway is still a person).")
    track_free_evidence_share: float = param(
        0.5, unit="1", ge=0,
        doc="... and the navigator takes a track for moving only once, in some scan, at least this share of its hits "
            "fell in cells the laser saw empty before (free-space evidence: something came into them).")
    track_radius_window_s: float = param(
        5.0, unit="s", ge=0,
        doc="a track's body radius is the largest cluster radius over this last stretch of time, s.")
    track_radius_margin_m: float = param(
        0.05, unit="m", ge=0,
        doc="added to that body radius for the track's radius, metres.")
    predict_sigma: float = param(
        2.0, unit="1", ge=0,
        doc="the predicted radius grows by this many standard deviations of the predicted position, whose covariance "
            "the constant-velocity model propagates.")
    predict_reversal: float = param(
        0.0, unit="1", ge=0,
        doc="a moving obstacle may stop or turn back at any moment: its speed along its line of motion is taken to be "
            "anywhere from its tracked speed down to minus this fraction of it, so its predicted capsule runs from the"
            " constant-velocity position back to where it would be coming back (0 = it may stop; 1 = it may turn back "
            "at once, at full speed).")
    predict_max_growth_m: float = param(
        1.0, unit="m", ge=0,
        doc="the predicted radius grows by at most this much (covariance and turning allowance), metres.")

    def __post_init__(self):
        check_fields(self, "DWA")

    @property
    def control_period(self) -> float:
        """1 / controller_frequency, seconds."""
        return 1.0 / self.controller_frequency


#: group -> title, in the order of :func:`parameter_table`
GROUP_TITLES = {"robot": "robot (FourWheelDiffDrive)", "dwa": "DWA and navigation (DWAParams)"}


def parameter_table() -> list[ParamSpec]:
    """Every parameter of the local planner, robot first (group ``robot``: :class:`FourWheelDiffDrive`),
    then ``dwa`` (:class:`DWAParams`), as :class:`~ibjps.local.paramspec.ParamSpec` rows."""
    return [*specs(FourWheelDiffDrive, "robot"), *specs(DWAParams, "dwa")]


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


def default_params_yaml() -> str:
    """The YAML text of every parameter with its default, unit, range and meaning (``default_params.yaml``),
    from :func:`parameter_table`."""
    header = ["ibjps local planner parameters: every name, its default, [unit; range] and meaning.",
              "Generated from the declarations in ibjps/local/robot.py and ibjps/local/params.py",
              "(python -m ibjps.local.params, or ibjps params --write); do not edit.",
              "Pass a file with any subset of these keys to `ibjps simulate --params FILE` or `ibjps ros`."]
    return params_yaml(parameter_table(), header, GROUP_TITLES)


DEFAULT_PARAMS_FILE = Path(__file__).with_name("default_params.yaml")

if __name__ == "__main__":
    DEFAULT_PARAMS_FILE.write_text(default_params_yaml(), encoding="utf-8")
    print(f"wrote {DEFAULT_PARAMS_FILE} (ibjps params --write also rewrites docs/parameters.md)")
