# Fig. 16: open-loop bending Bode sweep of the 46 inch robot, held at full length. Two
# opposite sPAMs (1 at 0 deg, 2 at 180 deg) get p = 5 +- 4 sin(2 pi f t) kPa, 3 cycles per
# frequency from 0.05 to 2 Hz (the paper swept 0-2 Hz). On a table: gravity off. The cutoff
# (curvature amplitude ratio below 1/sqrt 2) is below 0.5 Hz and falls with length.
name: fig16_bode_46in
robot: ../robots/fig16_46in.yaml
truth: ../robots/fig16_46in.yaml
physics: ../robots/paper_physics.yaml
camera: ../cameras/tip_fisheye_170.yaml
duration_s: 157.500
seed: 16
base_pose: {position_m: [0.0, 0.0, 0.25], rpy_deg: [-90, 0, -90]}   # base z = world +x, base y = down
growth: {initial_alpha: 1.0, rate_per_s: 0.0, main_tube_kpa: 13.8}
initial_spam_pressures_kpa: [5.0, 5.0, 0.0]
open_loop:
  spam_pressures_kpa: [5.0, 5.0, 0.0]
  sweep: {spams: [1, 2], offset_kpa: 5.0, amplitude_kpa: 4.0, cycles_per_frequency: 3.0, settle_s: 6.0,
          frequencies_hz: [0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0]}
noise: {pressure_kpa: 0.05, imu_mps2: 0.03, imu_bias_mps2: 0.05, camera_read_dn: 1.5, camera_shot_dn: 0.25}
effects: {gravity: false, tip_mass: false, spam_saturation: false, hysteresis: false}
