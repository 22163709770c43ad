# Our version of IR-SIM's dynamic-obstacle example (usage/12dynamic_obstacle): a 10 m x 10 m world where a
# 1 m disc dashes across while a diff robot goes from (1, 1) to (9, 9); a tilted box stands beside it and an
# unobstructed polyline crosses the way. The example's robot has no laser; ours has one.
world:
  width: 10
  height: 10
  step_time: 0.1
  sample_time: 0.1
  offset: [0, 0]
  collision_mode: 'unobstructed_obstacles'
  control_mode: 'auto'

robot:
  - kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.2}
    state: [1, 1, 0]
    goal: [9, 9, 0]
    vel_min: [-1, -1]
    sensors:
      - {type: 'lidar2d', range_min: 0, range_max: 6, angle_range: 4.71, number: 181, noise: False}

obstacle:
  - kinematics: {name: 'omni'}
    behavior: {name: 'dash'}
    shape: {name: 'circle', radius: 1.0}
    state: [5, 5, 0]
    goal: [8, 2, 0]
    vel_max: [0.5, 0.5]
  - {shape: {name: 'rectangle', length: 1.5, width: 1.2}, state: [6, 5, 1]}
  - {shape: {name: 'linestring', vertices: [[5, 5], [4, 0], [1, 6]]}, state: [0, 0, 0], unobstructed: True}
