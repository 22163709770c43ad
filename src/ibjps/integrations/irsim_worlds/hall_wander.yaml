# A 16 m x 12 m hall split into three rooms by two inner walls, each with a 1.2 m doorway (the lower one in
# the first wall, the upper one in the second), so the way from the west room to the east room zigzags.
# Two boxes stand on that way and are not on the robot's map: it finds them with its laser.
# Six ORCA obstacles wander, two in each room (IR-SIM's `rvo` behaviour with `wander`), at 0.4 to 1.0 m/s;
# `unobstructed_obstacles` lets them pass each other while the robot stops on contact.
# IR-SIM reads the `irsim:` block; ibjps reads `ibjps: unknown` (the names of obstacles left off the map).
irsim:
  world:
    width: 16
    height: 12
    step_time: 0.1             # the controller period (10 Hz)
    sample_time: 0.1
    offset: [0, 0]
    collision_mode: 'unobstructed_obstacles'
    control_mode: 'auto'

  robot:
    - kinematics: {name: 'diff'}
      shape: {name: 'circle', radius: 0.25}
      state: [1.5, 6.0, 0]
      goal: [14.5, 6.0, 0]
      vel_max: [1.0, 1.5]
      vel_min: [-0.5, -1.5]     # below 0 so the back-off recovery can reverse
      acce: [1.0, 3.0]
      sensors:
        - type: 'lidar2d'
          range_min: 0
          range_max: 8
          angle_range: 4.71    # 270 degrees
          number: 271
          noise: False

  obstacle:
    # outer walls
    - {name: wall_south, shape: {name: 'rectangle', length: 16.0, width: 0.2}, state: [8.0, 0.1, 0]}
    - {name: wall_north, shape: {name: 'rectangle', length: 16.0, width: 0.2}, state: [8.0, 11.9, 0]}
    - {name: wall_west, shape: {name: 'rectangle', length: 0.2, width: 12.0}, state: [0.1, 6.0, 0]}
    - {name: wall_east, shape: {name: 'rectangle', length: 0.2, width: 12.0}, state: [15.9, 6.0, 0]}
    # inner wall at x = 5.5, doorway from y = 2.5 to 3.7
    - {name: wall_a_low, shape: {name: 'rectangle', length: 0.2, width: 2.3}, state: [5.5, 1.35, 0]}
    - {name: wall_a_high, shape: {name: 'rectangle', length: 0.2, width: 8.1}, state: [5.5, 7.75, 0]}
    # inner wall at x = 10.5, doorway from y = 8.3 to 9.5
    - {name: wall_b_low, shape: {name: 'rectangle', length: 0.2, width: 8.1}, state: [10.5, 4.25, 0]}
    - {name: wall_b_high, shape: {name: 'rectangle', length: 0.2, width: 2.3}, state: [10.5, 10.65, 0]}
    # boxes the map does not show, on the straight lines between the doorways and to the goal
    - {name: box_a, shape: {name: 'rectangle', length: 1.0, width: 1.0}, state: [8.0, 6.0, 0.3]}
    - {name: box_b, shape: {name: 'rectangle', length: 0.8, width: 0.8}, state: [12.5, 7.5, 0]}
    # wandering people, two per room: each picks random goals inside its room
    - name: walker_1
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [3.0, 9.5, 0]
      vel_max: [0.4, 0.4]
      vel_min: [-0.4, -0.4]
      behavior: {name: 'rvo', wander: True, range_low: [0.6, 0.6, -3.14], range_high: [4.9, 11.4, 3.14], vxmax: 0.4, vymax: 0.4, factor: 1.0}
    - name: walker_2
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [3.5, 2.0, 0]
      vel_max: [0.5, 0.5]
      vel_min: [-0.5, -0.5]
      behavior: {name: 'rvo', wander: True, range_low: [0.6, 0.6, -3.14], range_high: [4.9, 11.4, 3.14], vxmax: 0.5, vymax: 0.5, factor: 1.0}
    - name: walker_3
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [7.0, 9.5, 0]
      vel_max: [0.6, 0.6]
      vel_min: [-0.6, -0.6]
      behavior: {name: 'rvo', wander: True, range_low: [6.1, 0.6, -3.14], range_high: [9.9, 11.4, 3.14], vxmax: 0.6, vymax: 0.6, factor: 1.0}
    - name: walker_4
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [9.0, 2.5, 0]
      vel_max: [0.8, 0.8]
      vel_min: [-0.8, -0.8]
      behavior: {name: 'rvo', wander: True, range_low: [6.1, 0.6, -3.14], range_high: [9.9, 11.4, 3.14], vxmax: 0.8, vymax: 0.8, factor: 1.0}
    - name: walker_5
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [12.5, 2.5, 0]
      vel_max: [0.9, 0.9]
      vel_min: [-0.9, -0.9]
      behavior: {name: 'rvo', wander: True, range_low: [11.1, 0.6, -3.14], range_high: [15.4, 11.4, 3.14], vxmax: 0.9, vymax: 0.9, factor: 1.0}
    - name: walker_6
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [14.0, 10.0, 0]
      vel_max: [1.0, 1.0]
      vel_min: [-1.0, -1.0]
      behavior: {name: 'rvo', wander: True, range_low: [11.1, 0.6, -3.14], range_high: [15.4, 11.4, 3.14], vxmax: 1.0, vymax: 1.0, factor: 1.0}

ibjps:
  unknown: [box_a, box_b]
