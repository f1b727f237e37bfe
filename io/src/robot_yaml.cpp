#include "vine/io/robot_yaml.hpp"

#include "vine/io/csv.hpp"
#include "vine/io/yaml_archive.hpp"

namespace vine {

// The robot file's description (config/robot.yaml): every key required.
template <typename Archive>
void describe(Archive& a, BackboneParameters& b) {
  a.field("diameter_m", b.diameter_m);
  a.field("equilibrium_length_m", b.equilibrium_length_m);
  a.field("axial_stiffness_n_per_m", b.axial_stiffness_n_per_m);
  a.field("bending_stiffness_nm_per_rad", b.bending_stiffness_nm_per_rad);
}

template <typename Archive>
void describe(Archive& a, SpamParameters& s) {
  a.field("angle_deg", io::Degrees{s.angle_rad});
  a.field("equilibrium_length_m", s.equilibrium_length_m);
  a.field("stiffness_per_kpa_n_per_m", s.stiffness_per_kpa_n_per_m);
}

template <typename Archive>
void describe(Archive& a, RobotLimits& l) {
  a.field("max_pressure_kpa", l.max_pressure_kpa);
  a.field("main_tube_min_kpa", l.main_tube_min_kpa);
  a.field("main_tube_max_kpa", l.main_tube_max_kpa);
  a.field("alpha_min", l.alpha_min);
  a.field("alpha_max", l.alpha_max);
}

template <typename Archive>
void describe(Archive& a, RobotParameters& r) {
  a.field("backbone", r.backbone);
  a.field("spams", io::listed(r.spams, "sPAMs"));
  a.field("limits", r.limits);
}

}  // namespace vine

namespace vine::io {

RobotParameters parseRobotYaml(const std::string& text, const std::string& source) {
  YamlDocument document = YamlDocument::parse(text, source);
  const auto robot = readYaml<RobotParameters>(document, Presence::kRequired);
  document.validateWithLines([&] { robot.validate(); });
  return robot;
}

RobotParameters loadRobotYaml(const std::string& path) {
  return parseRobotYaml(readTextFile(path), path);
}

std::string robotYamlText(const RobotParameters& robot) { return yamlText(robot); }

void writeRobotYaml(const RobotParameters& robot, const std::string& path) {
  writeTextFileAtomically(path, robotYamlText(robot));
}

}  // namespace vine::io
