format: vine.jacobian_calibration.v1
utime_us: 1700000000000000
alpha: 0.2
pressures_kpa: [0, 0, 0]
image_jacobian_per_kpa:
  x: [0.031, -0.012, -0.019]
  y: [0.004, 0.027, -0.025]
s0: [0.0125, -0.0031]
feature_noise: 0.001
delta_kpa: 0.5
strokes_per_spam: 2
gravity_camera: [0.1, -9.7, 1.2]
