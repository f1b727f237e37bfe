# The "true" paper-like robot for simulation: config/robot.yaml as the controller
# believes it, but off the way a real robot is (each value within about 10 %, sPAM angles off
# by a few degrees, unequal sPAMs), so that scenarios run the controller on a wrong model.
backbone:
  diameter_m: 0.048
  equilibrium_length_m: 0.42
  axial_stiffness_n_per_m: 540.0
  bending_stiffness_nm_per_rad: 0.049
spams:
  - {angle_deg: 93.0, equilibrium_length_m: 0.355, stiffness_per_kpa_n_per_m: 16.2}
  - {angle_deg: 206.0, equilibrium_length_m: 0.359, stiffness_per_kpa_n_per_m: 13.9}
  - {angle_deg: 334.0, equilibrium_length_m: 0.356, stiffness_per_kpa_n_per_m: 15.1}
limits:
  max_pressure_kpa: 13.8
  main_tube_min_kpa: 6.9
  main_tube_max_kpa: 20.7
  alpha_min: 0.05
  alpha_max: 1.0
