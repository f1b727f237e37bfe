# Robots, cameras and rooms a lab has (docs/evaluate.md): the controller's model robot itself
# drawn (0.3-2 m: Fig. 16's 30-91 in and Fig. 8's 2 m included, any sPAM layout), the tip
# camera (fisheye or pinhole, 320x240 to 1280x720, 15-60 Hz), sensor noise x0.5 to x3, the
# lighting, the base pitch, and clutter (other lights, markers, obstacles with contact, a
# tunnel). Each block draws independently; the true robot is drawn around the drawn model
# as in the paper family.
name: wide
base_scenario: ../scenarios/fig19_grow_to_light.yaml
generator:
  reach_radius_per_length: 0.06     # a 2 m robot reaches within 12 cm, the 42 cm one 5 cm
model_robot:
  length_m: [0.3, 2.0]
  diameter_m: [0.03, 0.07]
  stiffness_factor: [0.5, 2.0]      # log-uniform: K, kappa, the three sPAMs together
  max_bend_deg: [60, 140]           # one sPAM at the limit, alpha = 1 (sets the sPAM strain)
  max_sag_deg: [5, 25]              # gravity alone, horizontal, alpha = 1 (stiffens the tube)
  spacing_error_max_deg: 15.0
camera:
  fisheye_probability: 0.5
  fisheye_fov_deg: [120, 178]       # Kannala-Brandt here: rays up to 89 deg off axis
  pinhole_fov_deg: [60, 90]
  resolutions:
    - {width_px: 320, height_px: 240}
    - {width_px: 640, height_px: 480}
    - {width_px: 800, height_px: 600}
    - {width_px: 1280, height_px: 720}
  rate_hz: [15, 60]
  exposure: [0.7, 1.4]
  effects:                          # each on with its probability (sim camera_effects:)
    motion_blur_probability: 0.3
    motion_blur_samples: 3
    exposure_fraction: [0.2, 0.8]   # of the frame period
    vignetting_probability: 0.5
    vignetting: [0.1, 0.5]          # brightness lost at the image corner
    auto_exposure_probability: 0.5
    auto_exposure_time_constant_s: [0.2, 1.0]
    auto_exposure_target_dn: [90, 130]
    jpeg_probability: 0.3
    jpeg_quality: [40, 90]
    rolling_shutter_probability: 0.3
    rolling_shutter_readout_fraction: [0.3, 0.9]   # of the frame period
room:
  noise_scale: [0.5, 3.0]           # log-uniform, every sensor noise of the base scenario
  lighting:
    - {name: indoor, ambient: [0.35, 0.55], sun: [0.3, 0.6]}
    - {name: sunlit, ambient: [0.25, 0.45], sun: [0.8, 1.2]}
    - {name: dim, ambient: [0.10, 0.20], sun: [0.0, 0.1], light_intensity_factor: [0.4, 0.8]}
  base_pitch_deg: [-30, 0, 30]      # base axis 30 deg down, horizontal, 30 deg up
clutter:
  max_lights: 2
  max_markers_other_colour: 2
  max_markers_same_colour: 1
  max_boxes: 2
  wall_probability: 0.3
  tunnel_probability: 0.25
  min_separation_deg: 15.0          # from each target where it is designated
  same_colour_min_distance_m: 1.0
  path_clearance_m: 0.05
