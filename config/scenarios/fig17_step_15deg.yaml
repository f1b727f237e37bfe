# Fig. 17: visual servo step response. The robot (42 cm, fully grown, no growth) points at
# light A straight ahead; at t = 1 s the operator designates light B, 15 degrees off the
# optical axis (to the image's right), both 1.5 m from the straight robot's tip (base z =
# 0.42 m). The paper settles below 5 % pixel error within 2 s.
name: fig17_step_15deg
robot: ../robot.yaml                   # the controller's model
truth: ../robots/truth_42cm.yaml       # the robot as it really is
physics: ../robots/paper_physics.yaml
camera: ../cameras/tip_fisheye_170.yaml
duration_s: 6.0
seed: 17
base_pose: {position_m: [0.0, 0.0, 0.25], rpy_deg: [-90, 0, -90]}   # base z = world +x, base y = down
growth: {initial_alpha: 1.0, rate_per_s: 0.0, main_tube_kpa: 13.8}
spin: {initial_deg: 0.0}
targets:                               # Base frame
  - {name: light_a, kind: light, position_m: [0.0, 0.0, 1.9200], switch_at_s: 1.0}
  - {name: light_b, kind: light, position_m: [0.3882, 0.0, 1.8689]}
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
noise: {pressure_kpa: 0.05, imu_mps2: 0.03, imu_bias_mps2: 0.05, camera_read_dn: 1.5, camera_shot_dn: 0.25}
effects: {gravity: true, tip_mass: true, spam_saturation: false, hysteresis: false}
