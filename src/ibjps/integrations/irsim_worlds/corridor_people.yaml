# A 20 m x 4 m corridor with two alcoves; four people walk up and down it (ORCA `rvo`, wandering between
# random goals along the corridor at 0.6 to 1.2 m/s) while the robot goes from the west end to the east end.
# A trolley stands in the corridor but not on the robot's map.
irsim:
  world:
    width: 20
    height: 4
    step_time: 0.1
    sample_time: 0.1
    offset: [0, 0]
    collision_mode: 'unobstructed_obstacles'
    control_mode: 'auto'

  robot:
    - kinematics: {name: 'diff'}
      shape: {name: 'circle', radius: 0.25}
      state: [1.0, 2.0, 0]
      goal: [19.0, 2.0, 0]
      vel_max: [1.0, 1.5]
      vel_min: [-0.5, -1.5]
      acce: [1.0, 3.0]
      sensors:
        - {type: 'lidar2d', range_min: 0, range_max: 8, angle_range: 4.71, number: 271, noise: False}

  obstacle:
    - {name: wall_south, shape: {name: 'rectangle', length: 20.0, width: 0.2}, state: [10.0, 0.1, 0]}
    - {name: wall_north, shape: {name: 'rectangle', length: 20.0, width: 0.2}, state: [10.0, 3.9, 0]}
    - {name: wall_west, shape: {name: 'rectangle', length: 0.2, width: 4.0}, state: [0.1, 2.0, 0]}
    - {name: wall_east, shape: {name: 'rectangle', length: 0.2, width: 4.0}, state: [19.9, 2.0, 0]}
    # pillars that narrow the corridor to 2.6 m in two places, leaving alcoves between them
    - {name: pillar_1, shape: {name: 'rectangle', length: 0.6, width: 0.6}, state: [6.0, 3.5, 0]}
    - {name: pillar_2, shape: {name: 'rectangle', length: 0.6, width: 0.6}, state: [8.0, 0.5, 0]}
    - {name: pillar_3, shape: {name: 'rectangle', length: 0.6, width: 0.6}, state: [13.0, 3.5, 0]}
    - {name: pillar_4, shape: {name: 'rectangle', length: 0.6, width: 0.6}, state: [15.0, 0.5, 0]}
    - {name: trolley, shape: {name: 'rectangle', length: 1.2, width: 0.6}, state: [10.5, 1.2, 0]}
    - name: person_1
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [17.0, 1.2, 0]
      vel_max: [1.2, 1.2]
      vel_min: [-1.2, -1.2]
      behavior: {name: 'rvo', wander: True, range_low: [1.0, 0.6, -3.14], range_high: [19.0, 3.4, 3.14], vxmax: 1.2, vymax: 1.2, factor: 1.0}
    - name: person_2
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [12.0, 2.8, 0]
      vel_max: [0.8, 0.8]
      vel_min: [-0.8, -0.8]
      behavior: {name: 'rvo', wander: True, range_low: [1.0, 0.6, -3.14], range_high: [19.0, 3.4, 3.14], vxmax: 0.8, vymax: 0.8, factor: 1.0}
    - name: person_3
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [7.0, 1.5, 0]
      vel_max: [0.6, 0.6]
      vel_min: [-0.6, -0.6]
      behavior: {name: 'rvo', wander: True, range_low: [1.0, 0.6, -3.14], range_high: [19.0, 3.4, 3.14], vxmax: 0.6, vymax: 0.6, factor: 1.0}
    - name: person_4
      kinematics: {name: 'omni'}
      shape: {name: 'circle', radius: 0.25}
      state: [4.0, 3.0, 0]
      vel_max: [1.0, 1.0]
      vel_min: [-1.0, -1.0]
      behavior: {name: 'rvo', wander: True, range_low: [1.0, 0.6, -3.14], range_high: [19.0, 3.4, 3.14], vxmax: 1.0, vymax: 1.0, factor: 1.0}

ibjps:
  unknown: [trolley]
