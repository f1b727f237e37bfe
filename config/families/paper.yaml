# The paper's robot (docs/evaluate.md): the controller's model, camera, room and scene are
# the base scenario's (Fig. 19's 42 cm robot and 170 deg fisheye); a true robot is drawn
# around the model and 1-3 reachable targets ahead of it. `vine evaluate`'s default family.
name: paper
base_scenario: ../scenarios/fig19_grow_to_light.yaml
generator:
  stiffness_spread: 0.20            # K, kappa, k_i of the true robot each x U(0.8, 1.2)
  spam_angle_spread_deg: 8.0        # psi_i + U(-8, 8) deg
  length_spread: 0.02               # l_eq, l_i_eq x U(0.98, 1.02)
  start_alpha_min: 0.15
  start_alpha_max: 0.7
  growth_rate_min_per_s: 0.02
  growth_rate_max_per_s: 0.05
  spin_rate_max_deg_per_s: 10.0
  spin_random_walk_max_deg_per_sqrt_s: 1.0
  targets_min: 1
  targets_max: 3
  light_probability: 0.5
  hidden_probability: 0.25
  hidden_min_s: 0.5
  hidden_max_s: 2.0
  min_off_axis_deg: 10.0
  max_off_axis_deg: 50.0
  view_margin: 0.8                  # and within 0.8 x the camera's in-view half angle
  max_pressure_fraction: 0.7
  min_alpha_step: 0.08
  min_target_distance_radii: 2.0
  reach_radius_m: 0.05
  reach_radius_per_length: 0.0
  plane_clearance_m: 0.05
  growth_start_s: 1.0
  overgrow_alpha: 0.10
  settle_s: 4.0
  max_draws_per_target: 300
