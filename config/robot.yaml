# The paper-like robot (Greer et al., Sec. II/V): 42 cm long, 4.8 cm backbone, three sPAMs
# at 90/210/330 degrees. Values at alpha = 1, SI units unless the key says otherwise.
# With these values one sPAM at 1.24, 3.83, 6.41 and 9.0 kPa (the paper's 0.18-1.305 psi
# growth trials) bends the robot about 28, 60, 76 and 87 degrees, a range like Fig. 14:
# K and kappa fix the stiffness ratio, l_i_eq / l_eq = 0.85 the sPAMs' maximum strain
# (saturation of Eq. 52), and k_i the pressure at which curvature rises (see docs/kinematics.md).
backbone:
  diameter_m: 0.048
  equilibrium_length_m: 0.42          # l_eq
  axial_stiffness_n_per_m: 500.0      # K
  bending_stiffness_nm_per_rad: 0.045 # kappa
spams:                                # exactly three, actuators 1..3
  - {angle_deg: 90.0, equilibrium_length_m: 0.357, stiffness_per_kpa_n_per_m: 15.0}  # psi_i, l_i_eq, k_i
  - {angle_deg: 210.0, equilibrium_length_m: 0.357, stiffness_per_kpa_n_per_m: 15.0}
  - {angle_deg: 330.0, equilibrium_length_m: 0.357, stiffness_per_kpa_n_per_m: 15.0}
limits:
  max_pressure_kpa: 13.8              # sPAM set-points
  main_tube_min_kpa: 6.9
  main_tube_max_kpa: 20.7
  alpha_min: 0.05
  alpha_max: 1.0
