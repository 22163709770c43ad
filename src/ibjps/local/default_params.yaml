# ibjps local planner parameters: every name, its default, [unit; range] and meaning.
# Generated from the declarations in ibjps/local/robot.py and ibjps/local/params.py
# (python -m ibjps.local.params, or ibjps params --write); do not edit.
# Pass a file with any subset of these keys to `ibjps simulate --params FILE` or `ibjps ros`.

# --- robot (FourWheelDiffDrive)
# [m; > 0] a = D/2, half the wheelbase (front-rear distance of the wheel centres), metres.
half_wheelbase_m: 0.1
# [m; > 0] b = H/2, half the track (left-right distance of the wheel centres), metres.
half_track_m: 0.103
# [m/s; > 0] forward speed limit, m/s (ROS ``max_vel_x``).
max_vel_x: 1.5
# [m/s; <= max_vel_x] lowest forward speed the local planner may choose, m/s (ROS ``min_vel_x``; < 0 allows
# reversing).
min_vel_x: 0.0
# [rad/s; > 0] angular speed limit, rad/s (ROS ``max_vel_theta``).
max_vel_theta: 2.0
# [m/s^2; > 0] linear acceleration limit, m/s^2 (ROS ``acc_lim_x``); also the braking limit.
acc_lim_x: 1.5
# [rad/s^2; > 0] angular acceleration limit, rad/s^2 (ROS ``acc_lim_theta``).
acc_lim_theta: 4.0
# [m/s; > 0] limit on every wheel's ground speed |V_A..V_D|, m/s (the motors' limit).
max_wheel_vel: 2.0
# [m; > 0] radius of the circle that contains the robot, metres (used when ``footprint_m`` is None).
robot_radius: 0.25
# [m; 2 numbers or null, each > 0] optional rectangular footprint ``(length, width)`` in metres, centred on the
# robot's origin; collision checks then cover the rectangle with circles (see :meth:`collision_circles`).
footprint_m: null
# [m/s; < 0] speed of the back-off recovery, m/s (negative = backwards).
escape_vel: -0.2

# --- DWA and navigation (DWAParams)
# [Hz; > 0] how often a velocity command is computed, Hz (move_base ``controller_frequency``); the dynamic
# window is what the acceleration limits reach in one period.
controller_frequency: 20.0
# [s; > 0] prediction horizon of every trajectory, seconds (ROS ``sim_time``).
sim_time: 2.0
# [1; >= 2] integration steps over the horizon (trajectory points checked and scored).
sim_steps: 30
# [1; >= 2] linear velocity samples in the window (ROS ``vx_samples``).
vx_samples: 25
# [1; >= 2] angular velocity samples in the window (ROS ``vth_samples``); vx_samples x vth_samples >= 1000.
vth_samples: 41
# [1; 0 or >= 2] target linear speeds of the ramp samples, trajectories that keep accelerating at the limits
# over the horizon (from min_vel_x to max_vel_x); 0 = the classic constant-twist DWA only.
ramp_vx_samples: 6
# [1; 0 or >= 2] target angular speeds of the ramp samples (from -max_vel_theta to max_vel_theta); 0 = none.
ramp_vth_samples: 9
# [1; >= 0] alpha of Eq. (8): weight of Heading, the angle between the trajectory's final yaw and the direction
# to the local goal, normalised by pi.
heading_weight: 0.3
# [1; >= 0] beta of Eq. (8): weight of Goal, the distance from the trajectory end to the local goal, normalised
# by the reach ``max_vel_x * sim_time``.
goal_weight: 1.0
# [1; >= 0] gamma of Eq. (8): weight of Path, the distance from the trajectory end to the global path,
# normalised by the reach ``max_vel_x * sim_time``. 0 gives the classic DWA without a path term.
path_weight: 0.6
# [1; >= 0] sigma of Eq. (8): weight of Occ, ``(occ_range - min(c, occ_range)) / occ_range`` for the
# trajectory's smallest gap c between the robot's collision circles (radius plus safety margin) and an obstacle
# (0 when c >= occ_range, 1 at contact); trajectories that would touch are discarded, never scored.
occdist_weight: 0.1
# [1; >= 0] tau of Eq. (8), the overall scale of G; it does not change which trajectory is chosen.
tau: 1.0
# [m/s; >= 0] when every trajectory meets a predicted moving obstacle (evading), each second by which a
# trajectory puts off its first predicted meeting (time to collision) is worth this many metres of predicted
# gap, m/s.
evade_ttc_weight: 1.0
# [m; > 0] clearance beyond which an obstacle no longer costs anything (the Occ term), metres.
occ_range: 0.5
# [1; >= 0] turning allowance of a predicted moving obstacle, as a fraction of its speed per second of
# prediction: its predicted radius grows by ``moving_uncertainty * speed * t`` at ``t`` s ahead, on top of the
# growth from its velocity's covariance (``predict_sigma``), because a person may turn aside whatever the
# constant-velocity model says (see ``ibjps.local.predictor``).
moving_uncertainty: 0.15
# [m; >= 0] gap the robot keeps from every obstacle on top of its radius, metres: a trajectory coming closer is
# discarded (and the global path is pruned with radius + margin, up to half a cell).
safety_margin: 0.05
# [m/s; >= 0] speed an obstacle hidden from the laser (round a corner) is assumed to come into view at, m/s: the
# robot drives no faster than lets it stop before such an obstacle reaches it (the blind-corner limit of
# ``ibjps.local.occlusion``); 0 = no limit (the default: on the suite's cluttered maps the limit cost more runs
# in timeouts than it saved from collisions, measured with the earlier navigator, see docs/changelog.md). 1.5 is
# the cautious setting for a robot among people.
occluded_obstacle_vel: 0.0
# [m; >= 0] radius assumed for such an obstacle, metres.
occluded_obstacle_radius: 0.3
# [s; >= 0] time from an obstacle coming into view to the robot braking, s (the tracker needs a few scans).
occluded_reaction_time: 0.2
# [m/s; >= 0] the blind-corner limit never asks for less than this forward speed, m/s (without a floor the robot
# would stop in every doorway; at 0.3 m/s it stops within 0.1 m).
occluded_min_vel: 0.3
# [m; >= 0] distance along the global path from the robot to the local goal, metres; 0 = ``max_vel_x *
# sim_time``.
lookahead: 0.0
# [rad; >= 0] when (nearly) stopped and facing more than this away from the path ahead, turn on the spot first,
# rad.
rotate_to_path_angle: 1.0
# [m; > 0] the goal is reached when the robot's centre is this close, metres (ROS ``xy_goal_tolerance``).
xy_goal_tolerance: 0.3
# [rad; > 0] heading tolerance at the goal, rad (ROS ``yaw_goal_tolerance``); only used when a goal yaw is
# given.
yaw_goal_tolerance: 0.2
# [s; > 0] if the robot has not moved ``oscillation_distance`` within this time it is stuck and recovers, s.
oscillation_timeout: 6.0
# [m; > 0] how far the robot must move to restart the oscillation timer, metres (ROS
# ``oscillation_reset_dist``).
oscillation_distance: 0.3
# [s; > 0] how long "no valid trajectory" is tolerated before recovering, s (move_base ``controller_patience``).
controller_patience: 2.0
# [s; >= 0] how long a failing global replan is retried before a recovery behaviour starts, s (move_base
# ``planner_patience``).
planner_patience: 5.0
# [s; >= 0] least time between two replans triggered by a blocked path, s (a moving obstacle crossing the path
# would otherwise trigger one per control step).
replan_min_interval: 1.0
# [s; >= 0] how long moving obstacles hold the robot up before it weighs waiting against going round them
# (``ibjps.local.waiting``), s; then again every ``replan_min_interval``. 0 = always wait.
moving_wait_timeout: 3.0
# [s; >= 0] how far ahead the wait is predicted: the robot waits only for a way that opens, by the moving
# obstacles' constant-velocity prediction, within this time, s.
wait_horizon_s: 10.0
# [s; >= 0] a way round keeps off where the moving obstacles are predicted to be over this time, s.
detour_horizon_s: 3.0
# [m; >= 0] how far ahead along the global path a newly sensed obstacle triggers a replan, metres; 0 = all of
# it.
replan_check_distance: 0.0
# [one of: dijkstra, astar, jps, bjps, JPS, BJPS, IHF-BJPS, IHFNO-BJPS, I-A*, ibjps, i-bjps, ia*, i-astar, a*]
# global planner for the first plan and every replan (any of ``ibjps.algorithm_names()``).
global_planner: ibjps
# [1; >= 0] recoveries (replan, rotate in place, back off, clear sensed obstacles) before a goal is aborted.
max_recoveries: 4
# [m; > 0] distance of the back-off recovery, metres.
back_off_distance: 0.3
# [m; >= 0] sensed obstacles farther than this from the robot are forgotten by the clearing recovery, metres
# (move_base ``conservative_reset_dist``).
conservative_reset_dist: 3.0
# [m; >= 0] a laser hit lies on a surface give or take this (about 4 standard deviations of the range noise),
# metres: the cell marked is this far behind the hit, and a beam clears only the cells it left this far before
# its end.
scan_surface_tolerance_m: 0.08
# [m; >= 0] a hit this close to a cell of the known map is that map, never a new obstacle or a track, metres
# (the range noise plus how far the map's cells may lie off the true surface).
scan_known_match_m: 0.1
# [m; > 0] laser hits closer than this are one cluster (single linkage), metres.
track_cluster_link_m: 0.3
# [1; >= 0] ... and never closer than this many beam spacings (range x angular resolution) at the hits' range,
# so a body far away, or with a missing return, is not split into pieces.
track_cluster_beam_gaps: 2.5
# [1; > 0] a cluster of fewer hits is noise, not an obstacle.
track_min_points: 3
# [m; > 0] a cluster wider than this (radius of the smallest circle round its hits) is structure (a wall), not a
# body whose centre can be seen: its track is never moving, metres.
track_max_radius_m: 1.0
# [m; > 0] standard deviation of a measured body centre per axis, metres (range noise and viewpoint); the edge
# resolution (hit spacing on the body) is added to it.
track_meas_noise_m: 0.05
# [m/s; > 0] standard deviation of each velocity component of a new track, m/s (how fast an unseen obstacle may
# be).
track_init_speed_sigma: 1.5
# [m^2/s^3; > 0] white-noise acceleration spectral density of the steady-motion model (constant velocity, Kalman
# filter), m^2/s^3: small, so that a speed is known well enough to tell moving from not.
track_accel_noise: 0.05
# [m^2/s^3; > 0] ... and of the manoeuvre model (turning, starting, stopping), m^2/s^3.
track_manoeuvre_noise: 3.0
# [1/s; > 0] how often a track switches between steady motion and manoeuvre (the interacting-multiple-model
# filter's Markov chain), per second.
track_manoeuvre_rate: 0.5
# [1; > 0] association gate: largest squared Mahalanobis distance of a cluster from a track's predicted position
# (chi-square, 2 degrees of freedom; 13.8 keeps 99.9 % of true matches).
track_gate_chi2: 13.8
# [1; > 0] a track is confirmed after this many updates (a new track that misses a scan before that is dropped).
track_confirm_hits: 3
# [s; > 0] a confirmed track not seen for this long is deleted, s.
track_max_unseen_s: 1.0
# [m/s; >= 0] a confirmed track whose speed is confidently above this is moving, m/s.
track_moving_speed: 0.2
# [1; >= 0] "confidently": the speed less this many standard deviations of it (from the filter's covariance).
track_moving_sigma: 2.0
# [s; >= 0] a moving track stays moving this long after its speed last was confidently above the threshold, s (a
# person who stops in a doorway is still a person).
track_moving_hold_s: 4.0
# [1; >= 0] ... and the navigator takes a track for moving only once, in some scan, at least this share of its
# hits fell in cells the laser saw empty before (free-space evidence: something came into them).
track_free_evidence_share: 0.5
# [s; >= 0] a track's body radius is the largest cluster radius over this last stretch of time, s.
track_radius_window_s: 5.0
# [m; >= 0] added to that body radius for the track's radius, metres.
track_radius_margin_m: 0.05
# [1; >= 0] the predicted radius grows by this many standard deviations of the predicted position, whose
# covariance the constant-velocity model propagates.
predict_sigma: 2.0
# [1; >= 0] a moving obstacle may stop or turn back at any moment: its speed along its line of motion is taken
# to be anywhere from its tracked speed down to minus this fraction of it, so its predicted capsule runs from
# the constant-velocity position back to where it would be coming back (0 = it may stop; 1 = it may turn back at
# once, at full speed).
predict_reversal: 0.0
# [m; >= 0] the predicted radius grows by at most this much (covariance and turning allowance), metres.
predict_max_growth_m: 1.0
