# A small walled 6 m x 6 m room with nothing in it: the shortest check that the robot drives to its goal.
world:
  width: 6
  height: 6
  step_time: 0.1
  sample_time: 0.1
  offset: [0, 0]
  collision_mode: 'stop'
  control_mode: 'auto'

robot:
  - kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.2}
    state: [1.0, 1.0, 0]
    goal: [5.0, 4.5, 0]
    vel_max: [1.0, 1.5]
    vel_min: [-0.5, -1.5]
    acce: [1.0, 3.0]
    sensors:
      - {type: 'lidar2d', range_min: 0, range_max: 6, angle_range: 4.71, number: 181, noise: False}

obstacle:
  - {name: wall_south, shape: {name: 'rectangle', length: 6.0, width: 0.2}, state: [3.0, 0.1, 0]}
  - {name: wall_north, shape: {name: 'rectangle', length: 6.0, width: 0.2}, state: [3.0, 5.9, 0]}
  - {name: wall_west, shape: {name: 'rectangle', length: 0.2, width: 6.0}, state: [0.1, 3.0, 0]}
  - {name: wall_east, shape: {name: 'rectangle', length: 0.2, width: 6.0}, state: [5.9, 3.0, 0]}
