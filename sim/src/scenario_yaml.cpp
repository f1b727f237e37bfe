#include "vine/sim/scenario_yaml.hpp"

#include <cmath>
#include <filesystem>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/strict_yaml.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::sim {

using namespace vine::io;  // the strict YAML reader and the robot file
using visp::loadCamera;

namespace {

using sim::Rgb;

// Small typed helpers on top of StrictYamlMap (strict_yaml.hpp).

template <int N>
Eigen::Matrix<double, N, 1> vectorOf(StrictYamlMap& m, const std::string& key) {
  const std::vector<double> v = m.numbers(key, N);
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data());
}

template <int N>
void readVector(StrictYamlMap& m, const std::string& key, Eigen::Matrix<double, N, 1>& value) {
  if (m.has(key)) value = vectorOf<N>(m, key);
}

void readRgb(StrictYamlMap& m, const std::string& key, Rgb& value) {
  if (!m.has(key)) return;
  const Eigen::Vector3d v = vectorOf<3>(m, key);
  value = Rgb{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
}

/// A list of numbers of any length (at least one).
std::vector<double> numberList(StrictYamlMap& m, const std::string& key) {
  const YAML::Node v = m.node()[key];
  if (!v || !v.IsSequence() || v.size() == 0) {
    m.fail(v ? v : m.node(), m.qualified(key) + ": must be a non-empty list of numbers");
  }
  return m.numbers(key, v.size());
}

/// Each element of the optional list `key`, read by `read(StrictYamlMap& item)`.
template <typename Read>
void readList(YamlDocument& document, StrictYamlMap& m, const std::string& key, Read read) {
  if (!m.has(key)) return;
  const YAML::Node list = m.child(key);
  if (!list.IsSequence()) m.fail(list, m.qualified(key) + ": must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string path = m.qualified(key) + "[" + std::to_string(i) + "]";
    document.key_lines[path] = list[i].Mark().line + 1;
    StrictYamlMap item(document, list[i], path);
    read(item);
    item.rejectUnknownKeys();
  }
}

/// Runs validate(); its "key: problem" gets the file and the line of the key, or of the
/// nearest enclosing key in the file (a default value has no line of its own).
template <typename Validate>
void validateWithLines(const YamlDocument& document, Validate validate) {
  try {
    validate();
  } catch (const InvalidInput& e) {
    const std::string message = e.what();
    std::string key = message.substr(0, message.find(':'));
    auto line = document.key_lines.find(key);
    while (line == document.key_lines.end() && key.find_last_of(".[") != std::string::npos) {
      key = key.substr(0, key.find_last_of(".["));
      line = document.key_lines.find(key);
    }
    throw InvalidInput(document.source + (line != document.key_lines.end() ? ":" + std::to_string(line->second) : "") +
                       ": " + message);
  }
}

// ---- physics file ------------------------------------------------------------------------

void readChamber(StrictYamlMap r, sim::ChamberParameters& c) {
  c.dead_volume_l = r.number("dead_volume_l");
  c.volume_per_length_l_per_m = r.number("volume_per_length_l_per_m");
  c.valve_max_flow_nl_per_min = r.number("valve_max_flow_nl_per_min");
  c.regulator_band_kpa = r.number("regulator_band_kpa");
  r.rejectUnknownKeys();
}

sim::RobotPhysics readPhysics(YamlDocument& document) {
  sim::RobotPhysics p;
  StrictYamlMap top = StrictYamlMap::root(document);
  p.segments = static_cast<int>(top.integer("segments"));
  StrictYamlMap mass = top.map("mass");
  p.mass.backbone_kg_per_m = mass.number("backbone_kg_per_m");
  p.mass.tip_kg = mass.number("tip_kg");
  mass.rejectUnknownKeys();
  StrictYamlMap force = top.map("spam_force");
  p.spam_force.max_tension_per_kpa_n = force.number("max_tension_per_kpa_n");
  p.spam_force.hysteresis_kpa = force.number("hysteresis_kpa");
  force.rejectUnknownKeys();
  StrictYamlMap pn = top.map("pneumatics");
  p.pneumatics.supply_kpa = pn.number("supply_kpa");
  pn.read("atmosphere_kpa", p.pneumatics.atmosphere_kpa);
  pn.read("critical_pressure_ratio", p.pneumatics.critical_pressure_ratio);
  pn.read("substep_s", p.pneumatics.substep_s);
  readChamber(pn.map("spam"), p.pneumatics.spam);
  readChamber(pn.map("main_tube"), p.pneumatics.main_tube);
  pn.rejectUnknownKeys();
  if (top.has("solver")) {
    StrictYamlMap solver = top.map("solver");
    solver.read("gradient_tolerance", p.solver.gradient_tolerance);
    solver.read("max_iterations", p.solver.max_iterations);
    solver.read("hessian_refresh_ratio", p.solver.hessian_refresh_ratio);
    solver.rejectUnknownKeys();
  }
  top.rejectUnknownKeys();
  return p;
}

// ---- scenario ----------------------------------------------------------------------------

void readPlane(StrictYamlMap& r, sim::PlaneSpec& p) {
  r.read("name", p.name);
  p.point_world_m = vectorOf<3>(r, "point_world_m");
  p.normal_world = vectorOf<3>(r, "normal_world");
  readVector(r, "axis_world", p.axis_world);
  readVector(r, "half_size_m", p.half_size_m);  // absent: an infinite plane
  readRgb(r, "rgb", p.rgb);
  p.checker_rgb = p.rgb;
  readRgb(r, "checker_rgb", p.checker_rgb);
  r.read("checker_m", p.checker_m);
}

void readScene(YamlDocument& document, StrictYamlMap r, sim::SceneSpec& s) {
  r.read("ambient", s.ambient);
  r.read("sun", s.sun);
  readVector(r, "sun_direction_world", s.sun_direction_world);
  readRgb(r, "background_rgb", s.background_rgb);
  r.read("blob_sigma_px", s.blob_sigma_px);
  readList(document, r, "planes", [&](StrictYamlMap& item) { readPlane(item, s.planes.emplace_back()); });
  readList(document, r, "boxes", [&](StrictYamlMap& item) {
    sim::BoxSpec& b = s.boxes.emplace_back();
    item.read("name", b.name);
    b.center_world_m = vectorOf<3>(item, "center_world_m");
    Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();
    readVector(item, "rpy_deg", rpy_deg);
    b.R_WorldBox = sim::rotationFromRpyDeg(rpy_deg);
    b.half_size_m = vectorOf<3>(item, "half_size_m");
    readRgb(item, "rgb", b.rgb);
  });
  readList(document, r, "tunnels", [&](StrictYamlMap& item) {
    sim::TunnelSpec& t = s.tunnels.emplace_back();
    item.read("name", t.name);
    t.start_world_m = vectorOf<3>(item, "start_world_m");
    t.end_world_m = vectorOf<3>(item, "end_world_m");
    t.radius_m = item.number("radius_m");
    readRgb(item, "rgb", t.rgb);
    t.inner_rgb = t.rgb;
    readRgb(item, "inner_rgb", t.inner_rgb);
    item.read("ring_m", t.ring_m);
  });
  readList(document, r, "lights", [&](StrictYamlMap& item) {
    sim::LightSpec& l = s.lights.emplace_back();
    item.read("name", l.name);
    l.position_m = vectorOf<3>(item, "position_world_m");
    item.read("radius_m", l.radius_m);
    item.read("intensity", l.intensity);
    readRgb(item, "rgb", l.rgb);
  });
  readList(document, r, "markers", [&](StrictYamlMap& item) {
    sim::MarkerSpec& m = s.markers.emplace_back();
    item.read("name", m.name);
    m.position_m = vectorOf<3>(item, "position_world_m");
    item.read("radius_m", m.radius_m);
    readRgb(item, "rgb", m.rgb);
  });
  r.rejectUnknownKeys();
}

void readTarget(YamlDocument& document, StrictYamlMap& r, sim::TargetSpec& t) {
  r.read("name", t.name);
  const std::string kind = r.string("kind");
  if (kind == "light") {
    t.kind = sim::TargetKind::kLight;
  } else if (kind == "marker") {
    t.kind = sim::TargetKind::kMarker;
  } else if (kind == "point") {
    t.kind = sim::TargetKind::kPoint;
  } else {
    r.fail(r.node()["kind"], r.qualified("kind") + ": must be 'light', 'marker' or 'point' (got '" + kind + "')");
  }
  t.position_m = vectorOf<3>(r, "position_m");
  r.read("reach_radius_m", t.reach_radius_m);
  if (r.has("switch_at_s") && r.has("switch_when_reached")) {
    r.fail(r.node()["switch_when_reached"], r.qualified("switch_when_reached") + ": give one switch rule, not two");
  }
  if (r.has("switch_at_s")) {
    t.switch_rule = sim::SwitchRule::kAtTime;
    t.switch_at_s = r.number("switch_at_s");
  } else if (r.has("switch_when_reached") && r.boolean("switch_when_reached")) {
    t.switch_rule = sim::SwitchRule::kWhenReached;
  }
  readList(document, r, "hidden_intervals", [&](StrictYamlMap& item) {
    t.hidden_intervals.push_back({item.number("from_s"), item.number("to_s")});
  });
  if (t.kind == sim::TargetKind::kLight) {  // appearance keys: only those of its kind
    t.light.position_m = t.position_m;
    r.read("radius_m", t.light.radius_m);
    r.read("intensity", t.light.intensity);
    readRgb(r, "rgb", t.light.rgb);
  } else if (t.kind == sim::TargetKind::kMarker) {
    t.marker.position_m = t.position_m;
    r.read("radius_m", t.marker.radius_m);
    readRgb(r, "rgb", t.marker.rgb);
  }
}

void readSpin(YamlDocument& document, StrictYamlMap r, sim::SpinModel& s) {
  r.read("initial_deg", s.initial_deg);
  r.read("rate_deg_per_s", s.rate_deg_per_s);
  r.read("random_walk_deg_per_sqrt_s", s.random_walk_deg_per_sqrt_s);
  readList(document, r, "script", [&](StrictYamlMap& item) {
    s.script.push_back({item.number("t_s"), item.number("beta_deg")});
  });
  r.rejectUnknownKeys();
}

void readOpenLoop(StrictYamlMap r, sim::OpenLoopSpec& o) {
  o.enabled = true;
  readVector(r, "spam_pressures_kpa", o.spam_pressures_kpa);
  if (r.has("sweep")) {
    StrictYamlMap s = r.map("sweep");
    o.has_sweep = true;
    const Eigen::Vector2d spams = vectorOf<2>(s, "spams");
    for (int i = 0; i < 2; ++i) {
      if (spams[i] != std::floor(spams[i])) s.fail(s.node()["spams"], s.qualified("spams") + ": must be two sPAM numbers in 1..3");
      o.sweep.spams[i] = static_cast<int>(spams[i]) - 1;  // 1-based in the file
    }
    o.sweep.offset_kpa = s.number("offset_kpa");
    o.sweep.amplitude_kpa = s.number("amplitude_kpa");
    o.sweep.frequencies_hz = numberList(s, "frequencies_hz");
    s.read("cycles_per_frequency", o.sweep.cycles_per_frequency);
    s.read("settle_s", o.sweep.settle_s);
    s.rejectUnknownKeys();
  }
  r.rejectUnknownKeys();
}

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
    top.fail(top.node()[key], key + ": in '" + relative + "': " + e.what());
  }
}

void readGrowth(StrictYamlMap g, sim::GrowthSchedule& growth) {
  growth.initial_alpha = g.number("initial_alpha");
  g.read("rate_per_s", growth.rate_per_s);
  g.read("start_s", growth.start_s);
  g.read("stop_s", growth.stop_s);
  g.read("main_tube_kpa", growth.main_tube_kpa);
  g.rejectUnknownKeys();
}

void readNoise(StrictYamlMap n, sim::NoiseOptions& o) {
  n.read("pressure_kpa", o.pressure_kpa);
  n.read("pressure_quantum_kpa", o.pressure_quantum_kpa);
  n.read("imu_mps2", o.imu_mps2);
  n.read("imu_bias_mps2", o.imu_bias_mps2);
  n.read("camera_read_dn", o.camera_read_dn);
  n.read("camera_shot_dn", o.camera_shot_dn);
  n.rejectUnknownKeys();
}

void readEffects(StrictYamlMap e, sim::Effects& effects) {
  e.read("gravity", effects.gravity);
  e.read("tip_mass", effects.tip_mass);
  e.read("spam_saturation", effects.spam_saturation);
  e.read("hysteresis", effects.hysteresis);
  e.rejectUnknownKeys();
}

// Contact (issue 17, sim/contact_options.hpp): every key optional, defaults in the struct.
void readContact(StrictYamlMap c, sim::ContactOptions& contact) {
  c.read("enabled", contact.enabled);
  c.read("stiffness_n_per_m", contact.stiffness_n_per_m);
  c.read("friction", contact.friction);
  c.read("slip_m", contact.slip_m);
  c.read("tunnel_wall_m", contact.tunnel_wall_m);
  c.read("samples_per_segment", contact.samples_per_segment);
  c.rejectUnknownKeys();
}

sim::Scenario readScenario(YamlDocument& document, const std::string& base_dir) {
  sim::Scenario s;
  s.source = document.source;
  StrictYamlMap top = StrictYamlMap::root(document);
  s.name = std::filesystem::path(document.source).stem().string();
  top.read("name", s.name);
  s.robot = loadReferenced<RobotParameters>(top, "robot", base_dir, s.robot_path, loadRobotYaml);
  s.truth = loadReferenced<RobotParameters>(top, "truth", base_dir, s.truth_path, loadRobotYaml);
  s.physics = loadReferenced<sim::RobotPhysics>(top, "physics", base_dir, s.physics_path, loadPhysicsYaml);
  s.camera = loadReferenced<KannalaBrandtCamera>(top, "camera", base_dir, s.camera_path, loadCamera);
  s.duration_s = top.number("duration_s");
  const std::int64_t seed = top.integer("seed");
  if (seed < 0) top.fail(top.node()["seed"], "seed: must be >= 0");
  s.seed = static_cast<std::uint64_t>(seed);
  StrictYamlMap pose = top.map("base_pose");
  s.base_pose.p_WorldBase_World = vectorOf<3>(pose, "position_m");
  s.base_pose.R_WorldBase = sim::rotationFromRpyDeg(vectorOf<3>(pose, "rpy_deg"));
  pose.rejectUnknownKeys();
  if (top.has("growth")) readGrowth(top.map("growth"), s.growth);
  if (top.has("spin")) readSpin(document, top.map("spin"), s.spin);
  readList(document, top, "targets", [&](StrictYamlMap& item) { readTarget(document, item, s.targets.emplace_back()); });
  if (top.has("scene")) readScene(document, top.map("scene"), s.scene);
  if (top.has("noise")) readNoise(top.map("noise"), s.noise);
  if (top.has("effects")) readEffects(top.map("effects"), s.effects);
  if (top.has("open_loop")) readOpenLoop(top.map("open_loop"), s.open_loop);
  if (top.has("contact")) readContact(top.map("contact"), s.contact);
  readVector(top, "initial_spam_pressures_kpa", s.initial_spam_pressures_kpa);
  if (top.has("imu_mount_rpy_deg")) s.R_CameraImu = sim::rotationFromRpyDeg(vectorOf<3>(top, "imu_mount_rpy_deg"));
  if (top.has("physics_step_us")) s.physics_step_us = top.integer("physics_step_us");
  if (top.has("shape_period_us")) s.shape_period_us = top.integer("shape_period_us");
  top.read("imu_rate_hz", s.imu_rate_hz);
  top.rejectUnknownKeys();
  return s;
}

}  // namespace

sim::RobotPhysics parsePhysicsYaml(const std::string& text, const std::string& source) {
  YamlDocument document = YamlDocument::parse(text, source);
  const sim::RobotPhysics physics = readPhysics(document);
  validateWithLines(document, [&] { physics.validate(); });
  return physics;
}

sim::RobotPhysics loadPhysicsYaml(const std::string& path) { return parsePhysicsYaml(readTextFile(path), path); }

sim::Scenario parseScenarioYaml(const std::string& text, const std::string& source, const std::string& base_dir) {
  YamlDocument document = YamlDocument::parse(text, source);
  const sim::Scenario scenario = readScenario(document, base_dir);
  validateWithLines(document, [&] { scenario.validate(); });
  return scenario;
}

sim::Scenario loadScenarioYaml(const std::string& path) {
  return parseScenarioYaml(readTextFile(path), path, std::filesystem::path(path).parent_path().string());
}

}  // namespace vine::sim
