# Physics of the paper's robots beyond their robot files (the simulator's): discretisation,
# masses, sPAM force effects and pneumatics. One tube for every length: volumes are per metre
# of robot, so a longer robot has larger chambers and bends more slowly (Fig. 16).
segments: 16                      # N of Eqs. 10-12
mass:
  backbone_kg_per_m: 0.012        # LDPE backbone and sPAMs with their o-rings
  tip_kg: 0.004                   # tip camera, IMU and cap
spam_force:
  max_tension_per_kpa_n: 0.45     # saturation T_max = 0.45 N/kPa * p, a 2.4 cm tube (effects.spam_saturation)
  hysteresis_kpa: 0.4             # play width between chamber and stiffness pressure (effects.hysteresis)
pneumatics:
  supply_kpa: 70.0                # gauge, upstream of the fill valves
  spam:                           # each of the three sPAMs (Clippard EV-P-like valve)
    dead_volume_l: 0.02           # tubing and fittings
    volume_per_length_l_per_m: 0.31   # a 2 cm bulged tube
    valve_max_flow_nl_per_min: 3.0
    regulator_band_kpa: 0.25      # open-loop set-points: full flow at 0.25 kPa error
  main_tube:
    dead_volume_l: 0.05
    volume_per_length_l_per_m: 1.8    # the 4.8 cm backbone
    valve_max_flow_nl_per_min: 20.0
    regulator_band_kpa: 0.5
solver:
  gradient_tolerance: 1.0e-8      # [N or N m]: tip errors below 1e-9 m
  max_iterations: 40
  hessian_refresh_ratio: 0.25
