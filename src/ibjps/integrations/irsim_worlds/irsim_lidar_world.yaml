# Our version of IR-SIM's lidar example world (usage/05lidar_world): a 10 m x 10 m world with a tilted box,
# two line walls (one of them unobstructed: the laser and the robot pass through it) and an unobstructed disc,
# a diff robot from (1, 1) to (9, 9) with a 180-degree laser mounted off its centre.
world:
  width: 10
  height: 10
  step_time: 0.1
  sample_time: 0.1
  offset: [0, 0]
  collision_mode: 'stop'
  control_mode: 'auto'

robot:
  - kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.2}
    state: [1, 1, 0]
    goal: [9, 9, 0]
    vel_min: [-1, -1]
    sensors:
      - {type: 'lidar2d', range_min: 0, range_max: 5, angle_range: 3.14, number: 200, noise: False,
         offset: [0.1, 0.1, 0.5]}

obstacle:
  - {shape: {name: 'circle', radius: 1.0}, state: [5, 5, 0], unobstructed: True}
  - {shape: {name: 'rectangle', length: 1.5, width: 1.2}, state: [6, 5, 1]}
  - {shape: {name: 'linestring', vertices: [[10, 5], [4, 0]]}, state: [0, 0, 0]}
  - {shape: {name: 'linestring', vertices: [[4, 0], [6, 7]]}, state: [0, 0, 0], unobstructed: True}
