# The true robot of the synthetic calibration set (data/calibration/README.md): like
# config/robot.yaml (the nominal, initial guess) but deliberately non-symmetric: unequal k_i and
# l_i_eq, sPAM angles off their nominal 90/210/330 degrees by +6, -7 and +11, and K, kappa and
# l_eq off the nominal values. Values at alpha = 1, SI units unless the key says otherwise.
backbone:
  diameter_m: 0.048
  equilibrium_length_m: 0.43          # l_eq (nominal 0.42)
  axial_stiffness_n_per_m: 620.0      # K (nominal 500: the stiffness gauge, see docs/calibration.md)
  bending_stiffness_nm_per_rad: 0.052 # kappa (nominal 0.045)
spams:
  - {angle_deg: 96.0, equilibrium_length_m: 0.360, stiffness_per_kpa_n_per_m: 12.0}
  - {angle_deg: 203.0, equilibrium_length_m: 0.352, stiffness_per_kpa_n_per_m: 17.5}
  - {angle_deg: 341.0, equilibrium_length_m: 0.365, stiffness_per_kpa_n_per_m: 14.0}
limits:
  max_pressure_kpa: 13.8
  main_tube_min_kpa: 6.9
  main_tube_max_kpa: 20.7
  alpha_min: 0.05
  alpha_max: 1.0
