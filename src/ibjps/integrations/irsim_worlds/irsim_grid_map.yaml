# Our version of IR-SIM's grid-map example (usage/10grid_map): the cave image IR-SIM ships (found by name in
# its package) as a 50 m x 50 m grid map, with a diff robot instead of the example's car, from (5, 5) to
# (40, 40). The map is the robot's known map; there are no other obstacles.
world:
  width: 50
  height: 50
  step_time: 0.1
  sample_time: 0.1
  offset: [0, 0]
  collision_mode: 'stop'
  control_mode: 'auto'
  obstacle_map: 'cave.png'
  mdownsample: 2

robot:
  - kinematics: {name: 'diff'}
    shape: {name: 'circle', radius: 0.4}
    state: [5, 5, 0]
    goal: [40, 40, 0]
    vel_max: [2, 1.5]
    vel_min: [-1, -1.5]
    acce: [1.5, 3.0]
    sensors:
      - {type: 'lidar2d', range_min: 0, range_max: 15, angle_range: 4.71, number: 181, noise: False}
