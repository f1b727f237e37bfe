# Visual servo options (Sec. IV; docs/servo.md). Every key is optional: an absent key keeps the
# default written here (the in-class defaults of vine::servo::ServoOptions). Angles in degrees.
# Loaded by vine::io::loadServoYaml; unknown keys are errors naming the file, line and key.
law:
  jacobian: calibrated          # calibrated: J_hat turned by beta (Eq. 51, the paper's way)
                                # model: L cV_f(beta) fV_n J from the kinematics (Eq. 34)
  solver: bvls                  # bvls: Eq. 44 on the step bounds, least pressure
                                # pseudo_inverse: Eq. 42 with clipping (baseline)
  control_period_s: 0.03333333333333333   # camera rate (30 Hz): dt of the first update
  max_step_interval_s: 0.2      # cap on the integration interval after a gap
  rate_limit_kpa_per_s: none    # optional |q_dot| bound, intersected with the step bounds
  target_inverse_depth_per_m: 0.0         # 1/Z for the model Jacobian (0: far target, Eq. 39)
gains:
  kp_tuned_per_s: 6.0           # K_p^*: tuned right after calibration [1/s]; with the
  kd_tuned: 0.2                 # K_d^*: damping (Eq. 43): stable up to 7x the calibrated J_s
                                # at 30 Hz frames and loop_delay_s (docs/servo.md, Gains)
  conservative_factor: 0.5      # Sec. IV-D: run K = K^* / 2
  length_aware: true            # scale gains by alpha_cal / alpha when alpha is known (IV-B)
  max_length_scale: 4.0         # bound on that factor (and on its inverse)
  loop_delay_s: 0.005           # frame-to-command delay the gains are chosen for (measured,
                                # docs/system.md); lockstep runs delay features by this much
rate:
  filter_time_constant_s: 0.05  # low-pass on s_dot from frame timestamps (0: none)
  max_gap_s: 0.25               # a longer gap between frames restarts s_dot
calibration:                    # start-up J_hat (Eqs. 45-47), from the straight robot (docs/servo.md)
  delta_kpa: 0.5                # first and smallest stroke d_i: levels 0 -> d_i (pre-load) -> 2 d_i
  strokes_per_spam: 2           # up-strokes per sPAM (each with its return to the pre-load)
  min_response_to_noise: 10.0   # grow d_i until an up-stroke moves the feature >= this x the noise at rest
  min_response: 0.001           # ... and >= this (normalised units, ~0.06 deg)
  max_bend_deg: 15.0            # no level bends the model further at this length (the stroke's bound)
  max_stroke_growth: 4.0        # a too small stroke grows at most this factor per try
  min_preload_response: 0.3     # the pre-load from 0 must move >= this x an up-stroke (past the play)
  max_repeat_disagreement: 0.2  # refuse if repeated strokes differ by more (x the response, + 3 sigma)
  max_up_return_disagreement: 0.2   # refuse if up and return strokes differ by more (same units)
  min_settle_wait_s: 0.6        # after each new level before settle detection
  settle_speed_per_s: 0.01      # fitted |s_dot| over the window below this = settled (~0.6 deg/s)
  window_samples: 15            # frames per settle window (level = mean, noise = scatter)
  settle_timeout_s: 8.0         # a level that does not settle in this time: refused
  target_lost_timeout_s: 0.5    # no target for this long: a loss (back to straight, wait, measure again)
  reacquire_timeout_s: 5.0      # after a loss, not seen again within this: refused
  max_target_losses: 3          # lost more often than this: refused
  min_column_ratio: 0.25        # each |J_i| >= this x the largest (a dead sPAM otherwise)
  min_singular_value_ratio: 0.2 # sigma_2 / sigma_1 of J_hat (near-degenerate below)
  require_positive_span: true   # columns must positively span the image plane
  hold_growth: true             # hold growth (VINE_GROWTH_CMD) during the strokes; released when accepted
  retries_at_once: 1            # after a refusal, calibrate again at once this many times (a disturbed attempt)
  retry_after_growth_alpha: 0.1 # then, calibrate again once alpha has grown this much (0: never)
online_jacobian:                # refine J_hat while servoing (RLS with forgetting; docs/servo.md)
  enabled: false                # false: J_hat stays as calibrated
  forgetting: 0.9               # lambda per update
  min_excitation_kpa: 0.15      # |dp| since the last update that triggers the next one
  max_anchor_age_s: 1.5         # an older baseline restarts without an update
  max_step_fraction: 0.1        # |change of J_hat| per update <= this x |J_hat|
  min_singular_value_ratio: 0.1 # an update that leaves sigma_2 / sigma_1 below this is refused
  initial_covariance_per_kpa2: 20.0  # P at a (re)calibration [1/kPa^2]
  max_covariance_per_kpa2: 100.0     # cap on P's diagonal (no wind-up)
  alpha_scale: 0.05             # the growth regressor's unit of alpha
spin:
  estimator: bend_checked       # none | eq50 (paper baseline) | model_aided (DESIGN.md sec. 3)
                                # | bend_checked: the model's bend scaled by k so that the
                                #   optical axis's elevation from gravity (beta-free) matches
                                #   the IMU's; k = 0 is Eq. 50, k = 1 model-aided (docs/servo.md:
                                #   the best of the three on vine evaluate's 200 runs)
  unobservable_cone_deg: 10.0   # gravity this close to the optical axis: hold beta, flag it
  imu_timeout_s: 0.5            # older IMU data: hold beta, flag it
  bend_scale_forgetting: 0.995  # bend_checked: per IMU sample (100 Hz: ~2 s memory)
  max_bend_scale: 1.5           # bend_checked: k in [0, this]
  bend_scale_prior_weight: 0.002 # bend_checked: pull toward k = 1 where the elevation says nothing
  bend_check_droop: false       # bend_checked: also estimate the tube's sag (c alpha^3), which
                                #   moves the elevation but not beta (opt-in: docs/servo.md)
  max_droop_deg: 30.0           # bend_checked: |c| <= this
  droop_prior_weight: 0.002     # bend_checked: pull toward c = 0
waypoints:
  aligned_threshold_deg: 1.0    # aligned: angular error below this ...
  aligned_dwell_s: 1.0          # ... for this long
  advance_when_aligned: true    # then switch to the next waypoint (else wait for the operator)
search:                         # after a loss: back toward the last tracked-and-steady set-point
  enabled: true                 # false: target lost holds the set-point
  return_rate_kpa_per_s: 2.0    # bound on |dp/dt| of that return (growth held meanwhile)
  steady_rate_per_s: 0.05       # steady: |s_dot| below this (normalised units/s, ~3 deg/s) ...
  steady_time_s: 0.3            # ... for this long
target_lost_timeout_s: 0.5      # servoing without the target this long: target lost (search)
manual_timeout_s: 0.5           # manual steering: a heading rate older than this counts as zero
stop_growth_on_loss: false      # true: the servo node also stops growth (VINE_GROWTH_CMD rate 0)
                                # when the target is lost; the operator resumes it
desired_feature_px: principal_point       # s*: principal_point or [u, v] in fisheye pixels
