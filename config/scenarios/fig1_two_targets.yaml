# Fig. 1: two targets in one growth. The robot grows to target 1 (a red ball on a perch);
# when the tip reaches it the operator designates target 2 (a green ball), and the robot
# steers and lengthens to reach it.
# The robot starts short (alpha 0.2, 8 cm): the start-up calibration (Sec. IV-D) bends it
# by 0.5 kPa strokes, and a near target's image barely moves when it is about half the
# robot's length beyond the tip (the bend turns the camera one way and shifts the tip the
# other; for a target at distance d the bearing changes by theta (1 - l / 2d)). At alpha 0.4
# target 1 sat right at that point and the calibration rightly refused ("response below the
# feature noise"); at 0.2 it is about 17 cm beyond the tip.
name: fig1_two_targets
robot: ../robot.yaml                   # the controller's model
truth: ../robots/truth_42cm.yaml       # the robot as it really is
physics: ../robots/paper_physics.yaml
camera: ../cameras/tip_fisheye_170.yaml
duration_s: 25.0
seed: 1
base_pose: {position_m: [0.0, 0.0, 0.25], rpy_deg: [-90, 0, -90]}   # base z = world +x, base y = down
growth: {initial_alpha: 0.2, rate_per_s: 0.035, start_s: 1.0, main_tube_kpa: 13.8}
spin: {initial_deg: 0.0, rate_deg_per_s: -0.5, random_walk_deg_per_sqrt_s: 0.5}
targets:                               # Base frame
  - {name: target_1, kind: marker, position_m: [0.07, -0.03, 0.25], reach_radius_m: 0.05, radius_m: 0.025,
     rgb: [0.85, 0.10, 0.10], switch_when_reached: true}
  - {name: target_2, kind: marker, position_m: [-0.08, -0.06, 0.38], reach_radius_m: 0.05, radius_m: 0.025,
     rgb: [0.10, 0.75, 0.20]}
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
    - {name: perch, center_world_m: [0.25, -0.07, 0.1275], half_size_m: [0.03, 0.03, 0.1275], rgb: [0.40, 0.28, 0.18]}
noise: {pressure_kpa: 0.05, imu_mps2: 0.03, imu_bias_mps2: 0.05, camera_read_dn: 1.5, camera_shot_dn: 0.25}
effects: {gravity: true, tip_mass: true, spam_saturation: true, hysteresis: true}
