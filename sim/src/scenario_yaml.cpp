#include "vine/sim/scenario_yaml.hpp"

#include <cmath>
#include <filesystem>

#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/yaml_archive.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::sim {

using io::Presence;
using io::StrictYamlMap;
using io::YamlDocument;

// ---- adaptors (io/yaml_archive.hpp) ------------------------------------------------------

void readScalar(StrictYamlMap& m, const std::string& key, Rgb& v) {
  Eigen::Vector3d rgb;
  io::readScalar(m, key, rgb);
  v = Rgb{static_cast<float>(rgb[0]), static_cast<float>(rgb[1]), static_cast<float>(rgb[2])};
}
/// Three decimals: a colour's float written as its double expansion would not read better.
std::string writeScalar(const Rgb& v) {
  const double channels[3] = {std::round(v.r * 1000.0) / 1000.0, std::round(v.g * 1000.0) / 1000.0,
                              std::round(v.b * 1000.0) / 1000.0};
  return io::numberList(channels, 3);
}

/// A rotation given as roll, pitch, yaw in degrees (rotationFromRpyDeg).
struct RpyDegrees {
  Eigen::Matrix3d& R;
};
void readScalar(StrictYamlMap& m, const std::string& key, RpyDegrees v) {
  Eigen::Vector3d rpy_deg;
  io::readScalar(m, key, rpy_deg);
  v.R = rotationFromRpyDeg(rpy_deg);
}
std::string writeScalar(const RpyDegrees& v) {
  const Eigen::Vector3d rpy_deg = rpyDegFromRotation(v.R);
  return io::numberList(rpy_deg.data(), 3);
}

/// Two sPAM numbers, 1-based in the file, 0-based in the struct.
struct SpamNumbers {
  std::array<int, 2>& spams;
};
void readScalar(StrictYamlMap& m, const std::string& key, SpamNumbers v) {
  Eigen::Vector2d spams;
  io::readScalar(m, key, spams);
  for (int i = 0; i < 2; ++i) {
    if (spams[i] != std::floor(spams[i])) m.failAt(key, "must be two sPAM numbers in 1..3");
    v.spams[i] = static_cast<int>(spams[i]) - 1;
  }
}

struct TargetKindName {
  TargetKind& kind;
};
void readScalar(StrictYamlMap& m, const std::string& key, TargetKindName v) {
  const std::string kind = m.string(key);
  if (kind == "light") {
    v.kind = TargetKind::kLight;
  } else if (kind == "marker") {
    v.kind = TargetKind::kMarker;
  } else if (kind == "point") {
    v.kind = TargetKind::kPoint;
  } else {
    m.failAt(key, "must be 'light', 'marker' or 'point' (got '" + kind + "')");
  }
}

/// switch_at_s (a time) and switch_when_reached (true): one switch rule at most.
struct SwitchAtTime {
  TargetSpec& target;
};
void readScalar(StrictYamlMap& m, const std::string& key, SwitchAtTime v) {
  if (m.has("switch_when_reached")) m.failAt("switch_when_reached", "give one switch rule, not two");
  v.target.switch_rule = SwitchRule::kAtTime;
  v.target.switch_at_s = m.number(key);
}
struct SwitchWhenReached {
  TargetSpec& target;
};
void readScalar(StrictYamlMap& m, const std::string& key, SwitchWhenReached v) {
  if (m.boolean(key)) v.target.switch_rule = SwitchRule::kWhenReached;
}

// ---- the physics file: every key required but those marked ------------------------------

template <typename Archive>
void describe(Archive& a, ChamberParameters& c) {
  a.field("dead_volume_l", c.dead_volume_l);
  a.field("volume_per_length_l_per_m", c.volume_per_length_l_per_m);
  a.field("valve_max_flow_nl_per_min", c.valve_max_flow_nl_per_min);
  a.field("regulator_band_kpa", c.regulator_band_kpa);
}

template <typename Archive>
void describe(Archive& a, PneumaticParameters& p) {
  a.field("supply_kpa", p.supply_kpa);
  a.optional("atmosphere_kpa", p.atmosphere_kpa);
  a.optional("critical_pressure_ratio", p.critical_pressure_ratio);
  a.optional("substep_s", p.substep_s);
  a.field("spam", p.spam);
  a.field("main_tube", p.main_tube);
}

template <typename Archive>
void describe(Archive& a, MassParameters& m) {
  a.field("backbone_kg_per_m", m.backbone_kg_per_m);
  a.field("tip_kg", m.tip_kg);
}

template <typename Archive>
void describe(Archive& a, SpamForceParameters& f) {
  a.field("max_tension_per_kpa_n", f.max_tension_per_kpa_n);
  a.field("hysteresis_kpa", f.hysteresis_kpa);
}

template <typename Archive>
void describe(Archive& a, SolverParameters& s) {
  a.field("gradient_tolerance", s.gradient_tolerance);
  a.field("max_iterations", s.max_iterations);
  a.field("hessian_refresh_ratio", s.hessian_refresh_ratio);
}

template <typename Archive>
void describe(Archive& a, RobotPhysics& p) {
  a.field("segments", p.segments);
  a.field("mass", p.mass);
  a.field("spam_force", p.spam_force);
  a.field("pneumatics", p.pneumatics);
  a.optional("solver", p.solver);  // its keys optional too
}

// ---- the scenario file: every key optional but those marked required ---------------------

template <typename Archive>
void describe(Archive& a, PlaneSpec& p) {
  a.field("name", p.name);
  a.required("point_world_m", p.point_world_m);
  a.required("normal_world", p.normal_world);
  a.field("axis_world", p.axis_world);
  if (Archive::kReading || p.half_size_m.allFinite()) a.field("half_size_m", p.half_size_m);  // absent: infinite
  a.field("rgb", p.rgb);
  if constexpr (Archive::kReading) p.checker_rgb = p.rgb;
  a.field("checker_rgb", p.checker_rgb);
  a.field("checker_m", p.checker_m);
}

template <typename Archive>
void describe(Archive& a, BoxSpec& b) {
  a.field("name", b.name);
  a.required("center_world_m", b.center_world_m);
  a.field("rpy_deg", RpyDegrees{b.R_WorldBox});
  a.required("half_size_m", b.half_size_m);
  a.field("rgb", b.rgb);
}

template <typename Archive>
void describe(Archive& a, TunnelSpec& t) {
  a.field("name", t.name);
  a.required("start_world_m", t.start_world_m);
  a.required("end_world_m", t.end_world_m);
  a.required("radius_m", t.radius_m);
  a.field("rgb", t.rgb);
  if constexpr (Archive::kReading) t.inner_rgb = t.rgb;
  a.field("inner_rgb", t.inner_rgb);
  a.field("ring_m", t.ring_m);
}

template <typename Archive>
void describe(Archive& a, LightSpec& l) {
  a.field("name", l.name);
  a.required("position_world_m", l.position_m);
  a.field("radius_m", l.radius_m);
  a.field("intensity", l.intensity);
  a.field("rgb", l.rgb);
}

template <typename Archive>
void describe(Archive& a, MarkerSpec& m) {
  a.field("name", m.name);
  a.required("position_world_m", m.position_m);
  a.field("radius_m", m.radius_m);
  a.field("rgb", m.rgb);
}

template <typename Archive>
void describe(Archive& a, SceneSpec& s) {
  a.field("ambient", s.ambient);
  a.field("sun", s.sun);
  a.field("sun_direction_world", s.sun_direction_world);
  a.field("background_rgb", s.background_rgb);
  a.field("blob_sigma_px", s.blob_sigma_px);
  a.field("planes", s.planes);
  a.field("boxes", s.boxes);
  a.field("tunnels", s.tunnels);
  a.field("lights", s.lights);
  a.field("markers", s.markers);
}

template <typename Archive>
void describe(Archive& a, TimeInterval& t) {
  a.required("from_s", t.from_s);
  a.required("to_s", t.to_s);
}

template <typename Archive>
void describe(Archive& a, TargetSpec& t) {
  a.field("name", t.name);
  a.required("kind", TargetKindName{t.kind});
  a.required("position_m", t.position_m);
  a.field("reach_radius_m", t.reach_radius_m);
  a.field("switch_at_s", SwitchAtTime{t});
  a.field("switch_when_reached", SwitchWhenReached{t});
  a.field("hidden_intervals", t.hidden_intervals);
  if (t.kind == TargetKind::kLight) {  // appearance keys: only those of its kind
    if constexpr (Archive::kReading) t.light.position_m = t.position_m;
    a.field("radius_m", t.light.radius_m);
    a.field("intensity", t.light.intensity);
    a.field("rgb", t.light.rgb);
  } else if (t.kind == TargetKind::kMarker) {  // a point of the scene has none
    if constexpr (Archive::kReading) t.marker.position_m = t.position_m;
    a.field("radius_m", t.marker.radius_m);
    a.field("rgb", t.marker.rgb);
  }
}

template <typename Archive>
void describe(Archive& a, GrowthSchedule& g) {
  a.required("initial_alpha", g.initial_alpha);
  a.field("rate_per_s", g.rate_per_s);
  a.field("start_s", g.start_s);
  a.field("stop_s", g.stop_s);
  a.field("main_tube_kpa", g.main_tube_kpa);
}

template <typename Archive>
void describe(Archive& a, SpinKeyframe& k) {
  a.required("t_s", k.t_s);
  a.required("beta_deg", k.beta_deg);
}

template <typename Archive>
void describe(Archive& a, SpinModel& s) {
  a.field("initial_deg", s.initial_deg);
  a.field("rate_deg_per_s", s.rate_deg_per_s);
  a.field("random_walk_deg_per_sqrt_s", s.random_walk_deg_per_sqrt_s);
  a.field("script", s.script);
}

template <typename Archive>
void describe(Archive& a, NoiseOptions& n) {
  a.field("pressure_kpa", n.pressure_kpa);
  a.field("pressure_quantum_kpa", n.pressure_quantum_kpa);
  a.field("imu_mps2", n.imu_mps2);
  a.field("imu_bias_mps2", n.imu_bias_mps2);
  a.field("camera_read_dn", n.camera_read_dn);
  a.field("camera_shot_dn", n.camera_shot_dn);
}

template <typename Archive>
void describe(Archive& a, Effects& e) {
  a.field("gravity", e.gravity);
  a.field("tip_mass", e.tip_mass);
  a.field("spam_saturation", e.spam_saturation);
  a.field("hysteresis", e.hysteresis);
}

template <typename Archive>
void describe(Archive& a, SweepSpec& s) {
  a.required("spams", SpamNumbers{s.spams});
  a.required("offset_kpa", s.offset_kpa);
  a.required("amplitude_kpa", s.amplitude_kpa);
  a.required("frequencies_hz", s.frequencies_hz);
  a.field("cycles_per_frequency", s.cycles_per_frequency);
  a.field("settle_s", s.settle_s);
}

template <typename Archive>
void describe(Archive& a, OpenLoopSpec& o) {
  a.field("spam_pressures_kpa", o.spam_pressures_kpa);
  a.field("sweep", io::flagged(o.sweep, o.has_sweep));
}

// Contact (sim/contact_options.hpp): every key optional, defaults in the struct.
template <typename Archive>
void describe(Archive& a, ContactOptions& c) {
  a.field("enabled", c.enabled);
  a.field("stiffness_n_per_m", c.stiffness_n_per_m);
  a.field("friction", c.friction);
  a.field("slip_m", c.slip_m);
  a.field("tunnel_wall_m", c.tunnel_wall_m);
  a.field("samples_per_segment", c.samples_per_segment);
}

// Camera effects (sim/camera_effects.hpp): every key optional, all off by default.
template <typename Archive>
void describe(Archive& a, CameraEffects& c) {
  a.field("exposure_s", c.exposure_s);
  a.field("motion_blur_samples", c.motion_blur_samples);
  a.field("vignetting", c.vignetting);
  a.field("auto_exposure", c.auto_exposure);
  a.field("auto_exposure_time_constant_s", c.auto_exposure_time_constant_s);
  a.field("auto_exposure_target_dn", c.auto_exposure_target_dn);
  a.field("jpeg_quality", c.jpeg_quality);
  a.field("rolling_shutter_readout_s", c.rolling_shutter_readout_s);
}

template <typename Archive>
void describe(Archive& a, BasePose& p) {
  a.field("position_m", p.p_WorldBase_World);
  a.field("rpy_deg", RpyDegrees{p.R_WorldBase});
}

// The scenario's own keys; robot, truth, physics and camera name files (readScenario).
template <typename Archive>
void describe(Archive& a, Scenario& s) {
  a.field("name", s.name);
  a.required("duration_s", s.duration_s);
  a.required("seed", s.seed);
  a.required("base_pose", s.base_pose);
  a.field("growth", s.growth);
  a.field("spin", s.spin);
  a.field("targets", s.targets);
  a.field("scene", s.scene);
  a.field("noise", s.noise);
  a.field("effects", s.effects);
  a.field("open_loop", io::flagged(s.open_loop, s.open_loop.enabled));
  a.field("contact", s.contact);
  a.field("camera_effects", s.camera_effects);
  a.field("initial_spam_pressures_kpa", s.initial_spam_pressures_kpa);
  a.field("imu_mount_rpy_deg", RpyDegrees{s.R_CameraImu});
  a.field("physics_step_us", s.physics_step_us);
  a.field("shape_period_us", s.shape_period_us);
  a.field("imu_rate_hz", s.imu_rate_hz);
}

namespace {

/// A file named by the scenario (path relative to the scenario's folder), loaded by `load`;
/// its own errors keep their file name and get the scenario's file, line and key in front.
template <typename T, typename Load>
T loadReferenced(StrictYamlMap& top, const std::string& key, const std::string& base_dir, std::string& path_out,
                 Load load) {
  const std::string relative = top.string(key);
  path_out = (std::filesystem::path(base_dir) / relative).lexically_normal().string();
  try {
    return load(path_out);
  } catch (const InvalidInput& e) {
    top.failAt(key, "in '" + relative + "': " + e.what());
  }
}

Scenario readScenario(YamlDocument& document, const std::string& base_dir) {
  Scenario s;
  s.source = document.source;
  s.name = std::filesystem::path(document.source).stem().string();
  StrictYamlMap top = StrictYamlMap::root(document);
  s.robot = loadReferenced<RobotParameters>(top, "robot", base_dir, s.robot_path, io::loadRobotYaml);
  s.truth = loadReferenced<RobotParameters>(top, "truth", base_dir, s.truth_path, io::loadRobotYaml);
  s.physics = loadReferenced<RobotPhysics>(top, "physics", base_dir, s.physics_path, loadPhysicsYaml);
  s.camera = loadReferenced<KannalaBrandtCamera>(top, "camera", base_dir, s.camera_path, visp::loadCamera);
  io::YamlReader::readStruct(top, s, Presence::kOptional);
  return s;
}

}  // namespace

RobotPhysics parsePhysicsYaml(const std::string& text, const std::string& source) {
  YamlDocument document = YamlDocument::parse(text, source);
  const auto physics = io::readYaml<RobotPhysics>(document, Presence::kRequired);
  document.validateWithLines([&] { physics.validate(); });
  return physics;
}

std::string physicsYamlText(const RobotPhysics& physics) { return io::yamlText(physics); }

namespace {
/// One block of a scenario file under its key, written by the block's description.
template <typename T>
struct ScenarioBlock {
  const char* key;
  T& value;
};
template <typename Archive, typename T>
void describe(Archive& a, ScenarioBlock<T>& b) {
  a.field(b.key, b.value);
}
template <typename T>
std::string blockText(const char* key, const T& value) {
  ScenarioBlock<T> block{key, const_cast<T&>(value)};  // the writer only reads
  return io::yamlText(block);
}
}  // namespace

std::string scenarioBlockYaml(const SceneSpec& scene) { return blockText("scene", scene); }
std::string scenarioBlockYaml(const BasePose& base_pose) { return blockText("base_pose", base_pose); }
std::string scenarioBlockYaml(const NoiseOptions& noise) { return blockText("noise", noise); }
std::string scenarioBlockYaml(const ContactOptions& contact) { return blockText("contact", contact); }
std::string scenarioBlockYaml(const CameraEffects& effects) { return blockText("camera_effects", effects); }

RobotPhysics loadPhysicsYaml(const std::string& path) { return parsePhysicsYaml(io::readTextFile(path), path); }

Scenario parseScenarioYaml(const std::string& text, const std::string& source, const std::string& base_dir) {
  YamlDocument document = YamlDocument::parse(text, source);
  const Scenario scenario = readScenario(document, base_dir);
  document.validateWithLines([&] { scenario.validate(); });
  return scenario;
}

Scenario loadScenarioYaml(const std::string& path) {
  return parseScenarioYaml(io::readTextFile(path), path, std::filesystem::path(path).parent_path().string());
}

}  // namespace vine::sim
