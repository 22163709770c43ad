# A 12 m x 10 m storeroom cluttered with shelves, crates and columns the map shows, plus three crates left
# where the map does not show them; the robot crosses it corner to corner.
irsim:
  world:
    width: 12
    height: 10
    step_time: 0.1
    sample_time: 0.1
    offset: [0, 0]
    collision_mode: 'stop'
    control_mode: 'auto'

  robot:
    - kinematics: {name: 'diff'}
      shape: {name: 'circle', radius: 0.25}
      state: [1.0, 1.0, 0.8]
      goal: [11.0, 9.0, 0]
      vel_max: [1.0, 1.5]
      vel_min: [-0.5, -1.5]
      acce: [1.0, 3.0]
      sensors:
        - {type: 'lidar2d', range_min: 0, range_max: 8, angle_range: 4.71, number: 271, noise: False}

  obstacle:
    - {name: wall_south, shape: {name: 'rectangle', length: 12.0, width: 0.2}, state: [6.0, 0.1, 0]}
    - {name: wall_north, shape: {name: 'rectangle', length: 12.0, width: 0.2}, state: [6.0, 9.9, 0]}
    - {name: wall_west, shape: {name: 'rectangle', length: 0.2, width: 10.0}, state: [0.1, 5.0, 0]}
    - {name: wall_east, shape: {name: 'rectangle', length: 0.2, width: 10.0}, state: [11.9, 5.0, 0]}
    - {name: shelf_1, shape: {name: 'rectangle', length: 3.0, width: 0.6}, state: [3.5, 3.0, 0]}
    - {name: shelf_2, shape: {name: 'rectangle', length: 3.0, width: 0.6}, state: [8.0, 3.0, 0]}
    - {name: shelf_3, shape: {name: 'rectangle', length: 0.6, width: 3.0}, state: [6.0, 6.5, 0]}
    - {name: shelf_4, shape: {name: 'rectangle', length: 2.5, width: 0.6}, state: [9.5, 6.5, 0]}
    - {name: column_1, shape: {name: 'circle', radius: 0.3}, state: [2.5, 6.0, 0]}
    - {name: column_2, shape: {name: 'circle', radius: 0.3}, state: [4.0, 8.0, 0]}
    - {name: column_3, shape: {name: 'circle', radius: 0.3}, state: [10.5, 4.5, 0]}
    - {name: crate_1, shape: {name: 'rectangle', length: 0.8, width: 0.8}, state: [1.5, 4.5, 0.4]}
    - {name: crate_2, shape: {name: 'rectangle', length: 0.8, width: 0.8}, state: [7.5, 8.5, 0.2]}
    - {name: crate_3, shape: {name: 'polygon', vertices: [[5.0, 4.4], [5.9, 4.6], [5.6, 5.3], [4.8, 5.1]]}, state: [0, 0, 0]}
    # left where the map does not show them
    - {name: lost_crate_1, shape: {name: 'rectangle', length: 0.7, width: 0.7}, state: [5.8, 1.8, 0.5]}
    - {name: lost_crate_2, shape: {name: 'rectangle', length: 0.7, width: 0.7}, state: [8.0, 4.8, 0]}
    - {name: lost_crate_3, shape: {name: 'circle', radius: 0.35}, state: [10.0, 8.0, 0]}

ibjps:
  unknown: [lost_crate_1, lost_crate_2, lost_crate_3]
