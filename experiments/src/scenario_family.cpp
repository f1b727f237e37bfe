#include "vine/experiments/scenario_family.hpp"

#include <cmath>
#include <filesystem>

#include "vine/config_error.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/yaml_archive.hpp"

namespace vine::experiments {

// ---- the file's keys: one description per struct (io/yaml_archive.hpp) -------------------

template <typename Archive>
void describe(Archive& a, GeneratorOptions& o) {
  a.field("stiffness_spread", o.stiffness_spread);
  a.field("spam_angle_spread_deg", o.spam_angle_spread_deg);
  a.field("length_spread", o.length_spread);
  a.field("start_alpha_min", o.start_alpha_min);
  a.field("start_alpha_max", o.start_alpha_max);
  a.field("growth_rate_min_per_s", o.growth_rate_min_per_s);
  a.field("growth_rate_max_per_s", o.growth_rate_max_per_s);
  a.field("spin_rate_max_deg_per_s", o.spin_rate_max_deg_per_s);
  a.field("spin_random_walk_max_deg_per_sqrt_s", o.spin_random_walk_max_deg_per_sqrt_s);
  a.field("targets_min", o.targets_min);
  a.field("targets_max", o.targets_max);
  a.field("light_probability", o.light_probability);
  a.field("hidden_probability", o.hidden_probability);
  a.field("hidden_min_s", o.hidden_min_s);
  a.field("hidden_max_s", o.hidden_max_s);
  a.field("min_off_axis_deg", o.min_off_axis_deg);
  a.field("max_off_axis_deg", o.max_off_axis_deg);
  a.field("view_margin", o.view_margin);
  a.field("max_pressure_fraction", o.max_pressure_fraction);
  a.field("min_alpha_step", o.min_alpha_step);
  a.field("min_target_distance_radii", o.min_target_distance_radii);
  a.field("reach_radius_m", o.reach_radius_m);
  a.field("reach_radius_per_length", o.reach_radius_per_length);
  a.field("plane_clearance_m", o.plane_clearance_m);
  a.field("growth_start_s", o.growth_start_s);
  a.field("overgrow_alpha", o.overgrow_alpha);
  a.field("settle_s", o.settle_s);
  a.field("max_draws_per_target", o.max_draws_per_target);
}

template <typename Archive>
void describe(Archive& a, ModelRobotDraw& m) {
  a.field("length_m", m.length_m);
  a.field("diameter_m", m.diameter_m);
  a.field("stiffness_factor", m.stiffness_factor);
  a.field("max_bend_deg", m.max_bend_deg);
  a.field("max_sag_deg", m.max_sag_deg);
  a.field("spacing_error_max_deg", m.spacing_error_max_deg);
}

template <typename Archive>
void describe(Archive& a, Resolution& r) {
  a.required("width_px", r.width_px);
  a.required("height_px", r.height_px);
}

template <typename Archive>
void describe(Archive& a, CameraEffectsDraw& e) {
  a.field("motion_blur_probability", e.motion_blur_probability);
  a.field("motion_blur_samples", e.motion_blur_samples);
  a.field("exposure_fraction", e.exposure_fraction);
  a.field("vignetting_probability", e.vignetting_probability);
  a.field("vignetting", e.vignetting);
  a.field("auto_exposure_probability", e.auto_exposure_probability);
  a.field("auto_exposure_time_constant_s", e.auto_exposure_time_constant_s);
  a.field("auto_exposure_target_dn", e.auto_exposure_target_dn);
  a.field("jpeg_probability", e.jpeg_probability);
  a.field("jpeg_quality", e.jpeg_quality);
  a.field("rolling_shutter_probability", e.rolling_shutter_probability);
  a.field("rolling_shutter_readout_fraction", e.rolling_shutter_readout_fraction);
}

template <typename Archive>
void describe(Archive& a, CameraDraw& c) {
  a.field("fisheye_probability", c.fisheye_probability);
  a.field("fisheye_fov_deg", c.fisheye_fov_deg);
  a.field("pinhole_fov_deg", c.pinhole_fov_deg);
  a.field("resolutions", io::listed(c.resolutions, "resolutions"));
  a.field("rate_hz", c.rate_hz);
  a.field("exposure", c.exposure);
  a.optional("effects", io::flagged(c.effects, c.draws_effects));
}

template <typename Archive>
void describe(Archive& a, LightingClass& l) {
  a.required("name", l.name);
  a.required("ambient", l.ambient);
  a.required("sun", l.sun);
  a.optional("light_intensity_factor", l.light_intensity_factor);
}

template <typename Archive>
void describe(Archive& a, RoomDraw& r) {
  a.field("noise_scale", r.noise_scale);
  a.required("lighting", io::listed(r.lighting, "lighting classes"));
  a.field("base_pitch_deg", r.base_pitch_deg);
}

template <typename Archive>
void describe(Archive& a, ClutterDraw& c) {
  a.field("max_lights", c.max_lights);
  a.field("max_markers_other_colour", c.max_markers_other_colour);
  a.field("max_markers_same_colour", c.max_markers_same_colour);
  a.field("max_boxes", c.max_boxes);
  a.field("wall_probability", c.wall_probability);
  a.field("tunnel_probability", c.tunnel_probability);
  a.field("min_separation_deg", c.min_separation_deg);
  a.field("same_colour_min_distance_m", c.same_colour_min_distance_m);
  a.field("path_clearance_m", c.path_clearance_m);
  a.field("max_draws_per_item", c.max_draws_per_item);
}

template <typename Archive>
void describe(Archive& a, ScenarioFamily& f) {
  a.required("name", f.name);
  a.required("base_scenario", f.base_scenario);
  a.optional("generator", f.generator);
  a.optional("model_robot", io::flagged(f.model_robot, f.draws_model_robot));
  a.optional("camera", io::flagged(f.camera, f.draws_camera));
  a.optional("room", io::flagged(f.room, f.draws_room));
  a.optional("clutter", io::flagged(f.clutter, f.draws_clutter));
}

// ---- validation -----------------------------------------------------------------------------

namespace {

void requireRange(const Range& r, const std::string& key, double lowest, double highest, bool open_low = false) {
  const bool ok = std::isfinite(r[0]) && std::isfinite(r[1]) && r[0] <= r[1] && (open_low ? r[0] > lowest : r[0] >= lowest) &&
                  r[1] <= highest;
  if (!ok) {
    throw ConfigError(key, "must be [min, max] with " + formatNumber(lowest) + (open_low ? " < " : " <= ") + "min <= max <= " +
                               formatNumber(highest));
  }
}

void requireIn(double v, const std::string& key, double lo, double hi) {
  if (!(std::isfinite(v) && v >= lo && v <= hi)) {
    throw ConfigError(key, "must be in [" + formatNumber(lo) + ", " + formatNumber(hi) + "]");
  }
}

void requireCount(int v, const std::string& key, int hi) {
  if (v < 0 || v > hi) throw ConfigError(key, "must be an integer in [0, " + std::to_string(hi) + "]");
}

}  // namespace

void ModelRobotDraw::validate() const {
  requireRange(length_m, "model_robot.length_m", 0.05, 10.0);
  requireRange(diameter_m, "model_robot.diameter_m", 0.005, 0.3);
  requireRange(stiffness_factor, "model_robot.stiffness_factor", 0.0, 100.0, true);
  requireRange(max_bend_deg, "model_robot.max_bend_deg", 5.0, 270.0);
  requireRange(max_sag_deg, "model_robot.max_sag_deg", 0.0, 60.0, true);
  requireIn(spacing_error_max_deg, "model_robot.spacing_error_max_deg", 0.0, 45.0);
}

void CameraEffectsDraw::validate() const {
  for (const auto& [value, key] : {std::pair{motion_blur_probability, "motion_blur_probability"},
                                   {vignetting_probability, "vignetting_probability"},
                                   {auto_exposure_probability, "auto_exposure_probability"},
                                   {jpeg_probability, "jpeg_probability"},
                                   {rolling_shutter_probability, "rolling_shutter_probability"}}) {
    requireIn(value, std::string("camera.effects.") + key, 0.0, 1.0);
  }
  if (motion_blur_samples < 2 || motion_blur_samples > sim::CameraEffects::kMaxMotionBlurSamples) {
    throw ConfigError("camera.effects.motion_blur_samples",
                      "must be in [2, " + std::to_string(sim::CameraEffects::kMaxMotionBlurSamples) + "]");
  }
  requireRange(exposure_fraction, "camera.effects.exposure_fraction", 0.0, 1.0, true);
  requireRange(vignetting, "camera.effects.vignetting", 0.0, 0.95);
  requireRange(auto_exposure_time_constant_s, "camera.effects.auto_exposure_time_constant_s", 0.0, 60.0, true);
  requireRange(auto_exposure_target_dn, "camera.effects.auto_exposure_target_dn", 0.0, 254.0, true);
  requireRange(jpeg_quality, "camera.effects.jpeg_quality", 1.0, 100.0);
  requireRange(rolling_shutter_readout_fraction, "camera.effects.rolling_shutter_readout_fraction", 0.0, 1.0, true);
}

void CameraDraw::validate() const {
  requireIn(fisheye_probability, "camera.fisheye_probability", 0.0, 1.0);
  requireRange(fisheye_fov_deg, "camera.fisheye_fov_deg", 20.0, 178.0);
  requireRange(pinhole_fov_deg, "camera.pinhole_fov_deg", 10.0, 120.0);
  if (resolutions.empty()) throw ConfigError("camera.resolutions", "must list at least one resolution");
  for (std::size_t i = 0; i < resolutions.size(); ++i) {
    const Resolution& r = resolutions[i];
    const std::string key = "camera.resolutions[" + std::to_string(i) + "]";
    if (r.width_px < 16 || r.width_px > 4096) throw ConfigError(key + ".width_px", "must be in [16, 4096]");
    if (r.height_px < 16 || r.height_px > 4096) throw ConfigError(key + ".height_px", "must be in [16, 4096]");
  }
  requireRange(rate_hz, "camera.rate_hz", 1.0, 500.0);
  requireRange(exposure, "camera.exposure", 0.0, 20.0, true);
  if (draws_effects) effects.validate();
}

void RoomDraw::validate() const {
  requireRange(noise_scale, "room.noise_scale", 0.0, 100.0);
  if (lighting.empty()) throw ConfigError("room.lighting", "must list at least one lighting class");
  for (std::size_t i = 0; i < lighting.size(); ++i) {
    const std::string key = "room.lighting[" + std::to_string(i) + "]";
    if (lighting[i].name.empty()) throw ConfigError(key + ".name", "must not be empty");
    requireRange(lighting[i].ambient, key + ".ambient", 0.0, 10.0);
    requireRange(lighting[i].sun, key + ".sun", 0.0, 10.0);
    requireRange(lighting[i].light_intensity_factor, key + ".light_intensity_factor", 0.0, 100.0, true);
  }
  if (base_pitch_deg.empty()) throw ConfigError("room.base_pitch_deg", "must list at least one pitch");
  for (double pitch : base_pitch_deg) requireIn(pitch, "room.base_pitch_deg", -60.0, 60.0);
}

void ClutterDraw::validate() const {
  requireCount(max_lights, "clutter.max_lights", 10);
  requireCount(max_markers_other_colour, "clutter.max_markers_other_colour", 10);
  requireCount(max_markers_same_colour, "clutter.max_markers_same_colour", 10);
  requireCount(max_boxes, "clutter.max_boxes", 10);
  requireIn(wall_probability, "clutter.wall_probability", 0.0, 1.0);
  requireIn(tunnel_probability, "clutter.tunnel_probability", 0.0, 1.0);
  requireIn(min_separation_deg, "clutter.min_separation_deg", 0.0, 90.0);
  requireIn(same_colour_min_distance_m, "clutter.same_colour_min_distance_m", 0.0, 100.0);
  requireIn(path_clearance_m, "clutter.path_clearance_m", 0.0, 10.0);
  if (max_draws_per_item < 1) throw ConfigError("clutter.max_draws_per_item", "must be >= 1");
}

void ScenarioFamily::validate() const {
  if (name.empty()) throw ConfigError("name", "must not be empty");
  generator.validate();
  if (draws_model_robot) model_robot.validate();
  if (draws_camera) camera.validate();
  if (draws_room) room.validate();
  if (draws_clutter) clutter.validate();
}

ScenarioFamily parseScenarioFamily(const std::string& text, const std::string& source, const std::string& base_dir) {
  io::YamlDocument document = io::YamlDocument::parse(text, source);
  ScenarioFamily family = io::readYaml<ScenarioFamily>(document, io::Presence::kOptional);
  document.validateWithLines([&] { family.validate(); });
  family.source = source;
  family.base_scenario = (std::filesystem::path(base_dir) / family.base_scenario).lexically_normal().string();
  if (!std::filesystem::is_regular_file(family.base_scenario)) {
    throw InvalidInput(source + ":" + std::to_string(document.lineOf("base_scenario")) + ": base_scenario: '" +
                       family.base_scenario + "' is not a file");
  }
  return family;
}

ScenarioFamily loadScenarioFamily(const std::string& path) {
  return parseScenarioFamily(io::readTextFile(path), path, std::filesystem::path(path).parent_path().string());
}

std::string familyPath(const std::string& name_or_file, const std::string& config_dir) {
  namespace fs = std::filesystem;
  if (fs::is_regular_file(name_or_file)) return name_or_file;
  const bool bare_name = name_or_file.find('/') == std::string::npos && fs::path(name_or_file).extension().empty();
  const std::string shipped = config_dir + "/families/" + name_or_file + ".yaml";
  if (bare_name && fs::is_regular_file(shipped)) return shipped;
  throw InvalidInput("--family: '" + name_or_file + "' is neither a file nor a family of " + config_dir + "/families/");
}

}  // namespace vine::experiments
