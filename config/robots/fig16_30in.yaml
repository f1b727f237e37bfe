# Fig. 16's 30 inch robot (0.7620 m), of the same tube as config/robot.yaml: the 42 cm
# robot grown by a = 1.8143 (Eqs. 21-23): K, kappa and k_i divided by a, the equilibrium lengths
# multiplied by it. Two sPAMs face each other (psi = 0 and 180 deg) as in the paper's sweep
# ("two sPAMs placed radially opposite one another"); the third, at 90 deg, stays vented.
backbone:
  diameter_m: 0.048
  equilibrium_length_m: 0.7620
  axial_stiffness_n_per_m: 275.5906
  bending_stiffness_nm_per_rad: 0.024803
spams:
  - {angle_deg: 0.0, equilibrium_length_m: 0.6477, stiffness_per_kpa_n_per_m: 8.2677}
  - {angle_deg: 180.0, equilibrium_length_m: 0.6477, stiffness_per_kpa_n_per_m: 8.2677}
  - {angle_deg: 90.0, equilibrium_length_m: 0.6477, stiffness_per_kpa_n_per_m: 8.2677}
limits:
  max_pressure_kpa: 13.8
  main_tube_min_kpa: 6.9
  main_tube_max_kpa: 20.7
  alpha_min: 0.05
  alpha_max: 1.0
