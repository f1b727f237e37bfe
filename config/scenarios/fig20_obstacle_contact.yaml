# Fig. 20 with contact: a box stands right across the straight path and the light
# is straight behind it (the geometry Fig. 20's contact-free scenario had to give up: no
# constant-curvature body reaches behind it without passing through the box, test
# Fig20ContactGeometry). The operator first designates a waypoint to the left of the box;
# when the tip reaches it, the light. Growing on, the tube bears on the box's left side
# and its tip swings behind the box toward the light.
name: fig20_obstacle_contact
robot: ../robot.yaml                   # the controller's model
truth: ../robots/truth_42cm.yaml       # the robot as it really is
physics: ../robots/paper_physics.yaml
camera: ../cameras/tip_fisheye_170.yaml
duration_s: 30.0
seed: 20
base_pose: {position_m: [0.0, 0.0, 0.25], rpy_deg: [-90, 0, -90]}   # base z = world +x, base y = down
growth: {initial_alpha: 0.25, rate_per_s: 0.035, start_s: 1.0, main_tube_kpa: 13.8}
spin: {initial_deg: 0.0}
targets:                               # Base frame
  - {name: waypoint, kind: marker, position_m: [-0.10, 0.0, 0.19], reach_radius_m: 0.04, radius_m: 0.02,
     rgb: [0.95, 0.80, 0.10], switch_when_reached: true}
  - {name: light, kind: light, position_m: [-0.02, 0.0, 0.31], reach_radius_m: 0.05, intensity: 30.0}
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
    - {name: obstacle, center_world_m: [0.17, 0.0, 0.22], half_size_m: [0.015, 0.03, 0.22], rgb: [0.20, 0.35, 0.65]}
noise: {pressure_kpa: 0.05, imu_mps2: 0.03, imu_bias_mps2: 0.05, camera_read_dn: 1.5, camera_shot_dn: 0.25}
effects: {gravity: true, tip_mass: true, spam_saturation: true, hysteresis: true}
contact: {enabled: true, friction: 0.3}
