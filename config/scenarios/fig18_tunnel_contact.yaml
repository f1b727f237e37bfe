# Fig. 18 with contact, as the paper ran it: the operator designates the tunnel's
# entrance (a point of the scene: the tracker follows the mouth's own appearance, nothing is
# drawn there), so the servo steers the tip into the tunnel; once the tip is inside (within
# 3 cm of a point 2 cm inside the mouth) the light is designated, and the robot grows through
# the tunnel with its body constrained by the wall (3.5 cm inner radius: 11 mm of play for
# the 48 mm tube) and on to the light, 17 cm beyond the exit and 5 cm to the right. The
# tunnel is short (12 cm from 14 cm) so that the 42 cm robot has room to bend after it.
# (The entrance is not marked by a ball hung on the tunnel's axis: the tip would grow into
# the ball, which then covers the light, and no real robot could pass it.)
name: fig18_tunnel_contact
robot: ../robot.yaml                   # the controller's model
truth: ../robots/truth_42cm.yaml       # the robot as it really is
physics: ../robots/paper_physics.yaml
camera: ../cameras/tip_fisheye_170.yaml
duration_s: 30.0
seed: 18
base_pose: {position_m: [0.0, 0.0, 0.25], rpy_deg: [-90, 0, -90]}   # base z = world +x, base y = down
growth: {initial_alpha: 0.15, rate_per_s: 0.035, start_s: 1.0, main_tube_kpa: 13.8}
spin: {initial_deg: 0.0}
targets:                               # Base frame
  - {name: tunnel_entrance, kind: point, position_m: [0.0, 0.0, 0.16], reach_radius_m: 0.03, switch_when_reached: true}
  - {name: light, kind: light, position_m: [0.05, 0.0, 0.43], reach_radius_m: 0.05, intensity: 30.0}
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
  tunnels:
    - {name: tunnel, start_world_m: [0.14, 0.0, 0.25], end_world_m: [0.26, 0.0, 0.25], radius_m: 0.035,
       rgb: [0.75, 0.65, 0.45], inner_rgb: [0.55, 0.45, 0.30], ring_m: 0.03}
noise: {pressure_kpa: 0.05, imu_mps2: 0.03, imu_bias_mps2: 0.05, camera_read_dn: 1.5, camera_shot_dn: 0.25}
effects: {gravity: true, tip_mass: true, spam_saturation: true, hysteresis: true}
contact: {enabled: true, friction: 0.3}
