# A lost-then-reacquired target: Fig. 19's light is switched off for 1.5 s while the
# servo steers to it (scenario time, counted from the end of the start-up calibration, as
# growth.start_s is): the tracker loses it, the servo holds (TARGET_LOST), and when the light
# is back it re-acquires it and the robot still reaches it. Otherwise as fig19_grow_to_light.
name: target_lost_reacquired
robot: ../robot.yaml                   # the controller's model
truth: ../robots/truth_42cm.yaml       # the robot as it really is
physics: ../robots/paper_physics.yaml
camera: ../cameras/tip_fisheye_170.yaml
duration_s: 17.0
seed: 19
base_pose: {position_m: [0.0, 0.0, 0.25], rpy_deg: [-90, 0, -90]}   # base z = world +x, base y = down
growth: {initial_alpha: 0.4, rate_per_s: 0.04, start_s: 1.0, main_tube_kpa: 13.8}
spin: {initial_deg: 0.0, rate_deg_per_s: 1.0, random_walk_deg_per_sqrt_s: 0.5}
targets:                               # Base frame
  - {name: light, kind: light, position_m: [-0.11, -0.04, 0.36], reach_radius_m: 0.05, intensity: 30.0,
     hidden_intervals: [{from_s: 4.0, to_s: 5.5}]}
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
    - {name: left_wall, point_world_m: [1.0, 1.5, 1.2], normal_world: [0, -1, 0], axis_world: [1, 0, 0],
       half_size_m: [2.5, 1.2], rgb: [0.45, 0.55, 0.70], checker_rgb: [0.40, 0.50, 0.64], checker_m: 0.5}
    - {name: right_wall, point_world_m: [1.0, -1.5, 1.2], normal_world: [0, 1, 0], axis_world: [1, 0, 0],
       half_size_m: [2.5, 1.2], rgb: [0.70, 0.60, 0.45]}
  boxes:
    - {name: light_stand, center_world_m: [0.36, 0.11, 0.135], half_size_m: [0.03, 0.03, 0.135], rgb: [0.30, 0.30, 0.32]}
noise: {pressure_kpa: 0.05, imu_mps2: 0.03, imu_bias_mps2: 0.05, camera_read_dn: 1.5, camera_shot_dn: 0.25}
effects: {gravity: true, tip_mass: true, spam_saturation: true, hysteresis: true}
