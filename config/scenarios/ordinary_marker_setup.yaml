# An ordinary set-up, not shaped around the controller: the robot starts short
# (alpha 0.2, 8.4 cm), a red marker sits about 13 cm beyond the tip and 10 degrees off its axis,
# and the true robot's parameters are 5-25 % off the controller's model
# (robots/truth_off_5_25pct.yaml), with gravity, tip mass, saturation and hysteresis on. The
# start-up calibration must size its strokes for this (the old fixed 0.5 kPa strokes were
# refused here: "response below the feature noise"); then the operator grows the robot to the
# marker.
name: ordinary_marker_setup
robot: ../robot.yaml                   # the controller's model
truth: ../robots/truth_off_5_25pct.yaml
physics: ../robots/paper_physics.yaml
camera: ../cameras/tip_fisheye_170.yaml
duration_s: 20.0
seed: 12
base_pose: {position_m: [0.0, 0.0, 0.25], rpy_deg: [-90, 0, -90]}   # base z = world +x, base y = down
growth: {initial_alpha: 0.2, rate_per_s: 0.03, start_s: 1.0, main_tube_kpa: 13.8}
spin: {initial_deg: 0.0, rate_deg_per_s: 0.5, random_walk_deg_per_sqrt_s: 0.5}
targets:                               # Base frame: the tip is at z = 0.084 m
  - {name: marker, kind: marker, position_m: [0.02, -0.012, 0.213], reach_radius_m: 0.05, radius_m: 0.02,
     rgb: [0.85, 0.10, 0.10]}
scene:                            # World frame (z up); the robot grows along world +x
  ambient: 0.45
  sun: 0.55
  sun_direction_world: [0.3, 0.4, -1.0]
  background_rgb: [0.05, 0.05, 0.07]
  planes:
    - {name: floor, point_world_m: [0, 0, 0], normal_world: [0, 0, 1], axis_world: [1, 0, 0],
       rgb: [0.55, 0.55, 0.52], checker_rgb: [0.35, 0.35, 0.33], checker_m: 0.25}
    - {name: back_wall, point_world_m: [2.5, 0, 1.2], normal_world: [-1, 0, 0], axis_world: [0, 1, 0],
       half_size_m: [2.5, 1.2], rgb: [0.75, 0.72, 0.65]}
  boxes:
    - {name: stand, center_world_m: [0.213, -0.02, 0.121], half_size_m: [0.015, 0.015, 0.121], rgb: [0.40, 0.28, 0.18]}
noise: {pressure_kpa: 0.05, imu_mps2: 0.03, imu_bias_mps2: 0.05, camera_read_dn: 1.5, camera_shot_dn: 0.25}
effects: {gravity: true, tip_mass: true, spam_saturation: true, hysteresis: true}
