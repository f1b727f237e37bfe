#pragma once
// A family of robots, cameras and rooms for `vine evaluate --family FILE` (docs/evaluate.md,
// config/families/): the distributions the scenario generator draws from. A family file holds
//
//   name: wide
//   base_scenario: ../scenarios/fig19_grow_to_light.yaml   # relative to the family file
//   generator: {...}      # GeneratorOptions: the true robot around the model, targets, spin
//   model_robot: {...}    # optional: the controller's model itself is drawn (ModelRobotDraw)
//   camera: {...}         # optional: the tip camera is drawn (CameraDraw)
//   room: {...}           # optional: noise, lighting and base pose are drawn (RoomDraw)
//   clutter: {...}        # optional: distractors, obstacles and a tunnel (ClutterDraw)
//
// A block that is absent keeps the base scenario's own (robot, camera, noise, lighting, pose)
// and draws nothing, so a family with none of them (config/families/paper.yaml) is the
// generator of the paper's robot, scenario for scenario. The optional blocks draw from a
// stream of their own, separate from the generator's, so adding a block never changes what
// the generator draws for the true robot and the targets of the same (seed, index) given the
// same model.
//
// Ranges are [min, max] lists; a draw inside one is uniform unless the key says log-uniform.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vine/experiments/scenario_generator.hpp"

namespace vine::experiments {

using Range = std::array<double, 2>;  // [min, max]

/// The controller's model robot, drawn. Stiffnesses start from the base model's, scaled to
/// the drawn length as Eqs. 21-23 scale them with growth (K, kappa, k_i times l_base / l) and
/// kappa with the cube of the diameter (a pressurised tube's bending stiffness), then:
///   1. K, kappa and the sPAMs' k_i each times a log-uniform factor in stiffness_factor (one
///      factor for the three sPAMs: a robot's sPAMs are built alike, and the true robot's
///      differ from the model's by the generator's stiffness_spread);
///   2. the sPAMs' contraction l_i_eq / l_eq set so that sPAM 1 alone at the pressure limit
///      bends the model max_bend_deg (drawn) at alpha = 1 (a strain of at least 6 %, so the
///      true robot's sPAMs still contract; softer sPAMs give the bend where that is too much);
///   3. every stiffness (and the sPAMs' saturation tension) times a common factor >= 1,
///      raised step by step until the model's sag under gravity alone, straight out
///      horizontally at alpha = 1, is within max_sag_deg (drawn). A common factor leaves the
///      kinematics without gravity unchanged (DESIGN.md's first gauge).
/// The sPAMs sit at psi_1 = U(0, 360) deg, psi_2 = psi_1 + 120 + e_1, psi_3 = psi_2 + 120 + e_2,
/// e_k = U(-spacing_error_max_deg, +spacing_error_max_deg).
struct ModelRobotDraw {
  Range length_m{0.3, 2.0};
  Range diameter_m{0.03, 0.07};
  Range stiffness_factor{0.5, 2.0};  // log-uniform: K, kappa, the sPAMs' k_i
  Range max_bend_deg{60.0, 140.0};
  Range max_sag_deg{5.0, 25.0};
  double spacing_error_max_deg = 15.0;

  void validate() const;  // throws vine::InvalidInput naming "model_robot.KEY"
};

struct Resolution {
  int width_px = 640, height_px = 480;
};

/// The tip camera, drawn: a fisheye (equidistant, r_d = theta, with fov_deg across the
/// width) with probability fisheye_probability, else a pinhole (horizontal field of view
/// drawn; its r_d = tan(theta) fitted by Kannala-Brandt's k1..k4 over the image diagonal).
/// Resolution one of the list, rate uniform in rate_hz rounded to a whole number of the
/// simulator's ticks, exposure (the rendering's gain) uniform.
/// The Kannala-Brandt model images rays up to 90 deg off the axis only (theta = atan(r)), so
/// a fisheye's field is at most 178 deg here.
/// What the camera does to the image (sim::CameraEffects), each effect on with its own
/// probability: motion blur (motion_blur_samples poses over an exposure of a drawn share of
/// the frame period), vignetting, auto-exposure, JPEG and a rolling shutter (its readout a
/// drawn share of the frame period).
struct CameraEffectsDraw {
  double motion_blur_probability = 0.3;
  int motion_blur_samples = 3;
  Range exposure_fraction{0.2, 0.8};
  double vignetting_probability = 0.5;
  Range vignetting{0.1, 0.5};
  double auto_exposure_probability = 0.5;
  Range auto_exposure_time_constant_s{0.2, 1.0};
  Range auto_exposure_target_dn{90.0, 130.0};
  double jpeg_probability = 0.3;
  Range jpeg_quality{40.0, 90.0};
  double rolling_shutter_probability = 0.3;
  Range rolling_shutter_readout_fraction{0.3, 0.9};

  void validate() const;  // "camera.effects.KEY"
};

struct CameraDraw {
  double fisheye_probability = 0.5;
  Range fisheye_fov_deg{120.0, 178.0};
  Range pinhole_fov_deg{60.0, 90.0};
  std::vector<Resolution> resolutions{{320, 240}, {640, 480}, {800, 600}, {1280, 720}};
  Range rate_hz{15.0, 60.0};
  Range exposure{0.6, 1.4};
  bool draws_effects = false;
  CameraEffectsDraw effects;

  void validate() const;  // "camera.KEY"
};

/// A kind of lighting (the scene's ambient and sun, the target lights' intensity factor).
struct LightingClass {
  std::string name;
  Range ambient{0.35, 0.55};
  Range sun{0.3, 0.6};
  Range light_intensity_factor{1.0, 1.0};
};

/// Sensor noise (every noise of the scenario times one log-uniform factor), the lighting
/// (one class of the list, uniformly) and the base pose (one pitch of the list: the base
/// axis raised by it from the base scenario's; the base lifted so that the robot at full
/// length clears the floor).
struct RoomDraw {
  Range noise_scale{0.5, 3.0};
  std::vector<LightingClass> lighting;
  std::vector<double> base_pitch_deg{0.0};

  void validate() const;  // "room.KEY"
};

/// Clutter in the scene: lights and markers that are not the target, obstacle boxes, a wall
/// and a tunnel, with contact on when any obstacle is drawn. Every item keeps the drawn
/// targets reachable and visible: distractors lie at least min_separation_deg from every
/// target's bearing where it is designated and path_clearance_m from the true robot's body
/// along its way to the targets; obstacles keep that clearance from the body and hide no
/// target from where it is designated; a tunnel starts at the base and holds the body's first
/// part with path_clearance_m all round. Markers of a target's own colour lie at least
/// same_colour_min_distance_m from every target. An item that cannot be placed in
/// max_draws_per_item draws is left out (the scenario's comment says so).
struct ClutterDraw {
  int max_lights = 2;
  int max_markers_other_colour = 2;
  int max_markers_same_colour = 1;
  int max_boxes = 2;
  double wall_probability = 0.3;
  double tunnel_probability = 0.25;
  double min_separation_deg = 15.0;
  double same_colour_min_distance_m = 1.0;
  double path_clearance_m = 0.05;
  int max_draws_per_item = 200;

  void validate() const;  // "clutter.KEY"
};

struct ScenarioFamily {
  std::string name = "paper";
  std::string source;                // the family file (for messages)
  std::string base_scenario = "config/scenarios/fig19_grow_to_light.yaml";  // resolved
  GeneratorOptions generator;
  bool draws_model_robot = false;
  ModelRobotDraw model_robot;
  bool draws_camera = false;
  CameraDraw camera;
  bool draws_room = false;
  RoomDraw room;
  bool draws_clutter = false;
  ClutterDraw clutter;

  void validate() const;
};

/// Reads a family file strictly (unknown keys, missing required keys and bad ranges are
/// vine::InvalidInput naming FILE:LINE: key). base_scenario resolves against the file's folder.
ScenarioFamily loadScenarioFamily(const std::string& path);
ScenarioFamily parseScenarioFamily(const std::string& text, const std::string& source_name, const std::string& base_dir);

/// `--family` as the user gives it: a file, or the name of one of config/families/ (without
/// ".yaml") under `config_dir`.
std::string familyPath(const std::string& name_or_file, const std::string& config_dir);

}  // namespace vine::experiments
