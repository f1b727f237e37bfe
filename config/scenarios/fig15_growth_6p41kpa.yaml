# Fig. 15: open-loop growth at constant sPAM pressure, trial 0.93 psi (6.41 kPa) in sPAM 1.
# The paper grew the robot on a table under an overhead camera: gravity acts across the
# bending plane and the table carries it, so gravity is off here. Expected: constant
# curvature while growing (Sec. III-C), the tip deflecting from the straight line as Fig. 15.
name: fig15_growth_6p41kpa
robot: ../robot.yaml                   # the controller's model
truth: ../robots/truth_42cm.yaml       # the robot as it really is
physics: ../robots/paper_physics.yaml
camera: ../cameras/tip_fisheye_170.yaml
duration_s: 16.0
seed: 15
base_pose: {position_m: [0.0, 0.0, 0.25], rpy_deg: [-90, 0, -90]}   # base z = world +x, base y = down
growth: {initial_alpha: 0.3, rate_per_s: 0.05, start_s: 1.0, main_tube_kpa: 13.8}
initial_spam_pressures_kpa: [6.41, 0.0, 0.0]
open_loop: {spam_pressures_kpa: [6.41, 0.0, 0.0]}
noise: {pressure_kpa: 0.05, imu_mps2: 0.03, imu_bias_mps2: 0.05, camera_read_dn: 1.5, camera_shot_dn: 0.25}
effects: {gravity: false, tip_mass: false, spam_saturation: false, hysteresis: false}
