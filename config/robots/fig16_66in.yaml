# Fig. 16's 66 inch robot (1.6764 m), of the same tube as config/robot.yaml: the 42 cm
# robot grown by a = 3.9914 (Eqs. 21-23): K, kappa and k_i divided by a, the equilibrium lengths
# multiplied by it. Two sPAMs face each other (psi = 0 and 180 deg) as in the paper's sweep
# ("two sPAMs placed radially opposite one another"); the third, at 90 deg, stays vented.
backbone:
  diameter_m: 0.048
  equilibrium_length_m: 1.6764
  axial_stiffness_n_per_m: 125.2684
  bending_stiffness_nm_per_rad: 0.011274
spams:
  - {angle_deg: 0.0, equilibrium_length_m: 1.4249, stiffness_per_kpa_n_per_m: 3.7581}
  - {angle_deg: 180.0, equilibrium_length_m: 1.4249, stiffness_per_kpa_n_per_m: 3.7581}
  - {angle_deg: 90.0, equilibrium_length_m: 1.4249, stiffness_per_kpa_n_per_m: 3.7581}
limits:
  max_pressure_kpa: 13.8
  main_tube_min_kpa: 6.9
  main_tube_max_kpa: 20.7
  alpha_min: 0.05
  alpha_max: 1.0
