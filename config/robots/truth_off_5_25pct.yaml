# A true robot for an "ordinary set-up": config/robot.yaml as the controller
# believes it, but every parameter off by 5-25 % (as a robot built from the same drawings, not
# measured): backbone stiffer axially (+12 %) and in bending (+25 %), sPAM stiffnesses +20 %,
# -15 % and +8 %, sPAM equilibrium lengths -5 % to +5 % of their strain (l_eq - l_i_eq), angles
# off by up to 6 degrees.
backbone:
  diameter_m: 0.048
  equilibrium_length_m: 0.42
  axial_stiffness_n_per_m: 560.0      # model 500 (+12 %)
  bending_stiffness_nm_per_rad: 0.05625 # model 0.045 (+25 %)
spams:
  - {angle_deg: 96.0, equilibrium_length_m: 0.3538, stiffness_per_kpa_n_per_m: 18.0}   # +6 deg, strain +5 %, k +20 %
  - {angle_deg: 205.0, equilibrium_length_m: 0.3602, stiffness_per_kpa_n_per_m: 12.75} # -5 deg, strain -5 %, k -15 %
  - {angle_deg: 333.0, equilibrium_length_m: 0.3570, stiffness_per_kpa_n_per_m: 16.2}  # +3 deg, k +8 %
limits:
  max_pressure_kpa: 13.8
  main_tube_min_kpa: 6.9
  main_tube_max_kpa: 20.7
  alpha_min: 0.05
  alpha_max: 1.0
