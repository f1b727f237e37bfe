# A 2 m robot for the workspace of Fig. 8 (Sec. III-E). Backbone and sPAM stiffnesses of the
# 42 cm robot scaled to 2 m by Eqs. 21-23 (K, kappa and k_i divided by 2 / 0.42); the sPAMs'
# equilibrium strain is smaller (l_i_eq / l_eq = 0.96 instead of 0.85) so that at the full
# 13.8 kPa one sPAM bends the 2 m robot about 125 degrees rather than wrapping it into a
# spiral, which gives a steering surface like Fig. 8a.
backbone:
  diameter_m: 0.048
  equilibrium_length_m: 2.0
  axial_stiffness_n_per_m: 105.0
  bending_stiffness_nm_per_rad: 0.00945
spams:
  - {angle_deg: 90.0, equilibrium_length_m: 1.92, stiffness_per_kpa_n_per_m: 3.15}
  - {angle_deg: 210.0, equilibrium_length_m: 1.92, stiffness_per_kpa_n_per_m: 3.15}
  - {angle_deg: 330.0, equilibrium_length_m: 1.92, stiffness_per_kpa_n_per_m: 3.15}
limits:
  max_pressure_kpa: 13.8
  main_tube_min_kpa: 6.9
  main_tube_max_kpa: 20.7
  alpha_min: 0.05
  alpha_max: 1.0
