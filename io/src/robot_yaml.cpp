#include "vine/io/robot_yaml.hpp"

#include <cmath>
#include <sstream>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/strict_yaml.hpp"

namespace vine::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

RobotParameters readRobot(YamlDocument& document) {
  RobotParameters robot;
  StrictYamlMap top = StrictYamlMap::root(document);
  StrictYamlMap backbone = top.map("backbone");
  robot.backbone.diameter_m = backbone.number("diameter_m");
  robot.backbone.equilibrium_length_m = backbone.number("equilibrium_length_m");
  robot.backbone.axial_stiffness_n_per_m = backbone.number("axial_stiffness_n_per_m");
  robot.backbone.bending_stiffness_nm_per_rad = backbone.number("bending_stiffness_nm_per_rad");
  backbone.rejectUnknownKeys();

  const YAML::Node spams = top.child("spams");
  if (!spams.IsSequence() || spams.size() != kNumSpams) {
    top.fail(spams, "spams: must be a list of exactly 3 sPAMs (found " +
                        std::to_string(spams.IsSequence() ? spams.size() : 0) + ")");
  }
  for (int i = 0; i < kNumSpams; ++i) {
    StrictYamlMap spam(document, spams[i], "spams[" + std::to_string(i) + "]");
    robot.spams[i].angle_rad = spam.number("angle_deg") * kPi / 180.0;
    robot.spams[i].equilibrium_length_m = spam.number("equilibrium_length_m");
    robot.spams[i].stiffness_per_kpa_n_per_m = spam.number("stiffness_per_kpa_n_per_m");
    spam.rejectUnknownKeys();
  }

  StrictYamlMap limits = top.map("limits");
  robot.limits.max_pressure_kpa = limits.number("max_pressure_kpa");
  robot.limits.main_tube_min_kpa = limits.number("main_tube_min_kpa");
  robot.limits.main_tube_max_kpa = limits.number("main_tube_max_kpa");
  robot.limits.alpha_min = limits.number("alpha_min");
  robot.limits.alpha_max = limits.number("alpha_max");
  limits.rejectUnknownKeys();
  top.rejectUnknownKeys();
  return robot;
}

}  // namespace

RobotParameters parseRobotYaml(const std::string& text, const std::string& source) {
  YamlDocument document = YamlDocument::parse(text, source);
  const RobotParameters robot = readRobot(document);
  try {
    robot.validate();  // names the key first ("spams[1].equilibrium_length_m: ...")
  } catch (const InvalidInput& e) {
    document.rethrowWithLocation(e);
  }
  return robot;
}

RobotParameters loadRobotYaml(const std::string& path) {
  return parseRobotYaml(readTextFile(path), path);
}

std::string robotYamlText(const RobotParameters& robot) {
  std::ostringstream out;
  auto num = [](double v) { return formatNumber(v); };
  out << "backbone:\n"
      << "  diameter_m: " << num(robot.backbone.diameter_m) << "\n"
      << "  equilibrium_length_m: " << num(robot.backbone.equilibrium_length_m) << "\n"
      << "  axial_stiffness_n_per_m: " << num(robot.backbone.axial_stiffness_n_per_m) << "\n"
      << "  bending_stiffness_nm_per_rad: " << num(robot.backbone.bending_stiffness_nm_per_rad)
      << "\n"
      << "spams:\n";
  for (const SpamParameters& s : robot.spams) {
    out << "  - {angle_deg: " << num(s.angle_rad * 180.0 / kPi)
        << ", equilibrium_length_m: " << num(s.equilibrium_length_m)
        << ", stiffness_per_kpa_n_per_m: " << num(s.stiffness_per_kpa_n_per_m) << "}\n";
  }
  out << "limits:\n"
      << "  max_pressure_kpa: " << num(robot.limits.max_pressure_kpa) << "\n"
      << "  main_tube_min_kpa: " << num(robot.limits.main_tube_min_kpa) << "\n"
      << "  main_tube_max_kpa: " << num(robot.limits.main_tube_max_kpa) << "\n"
      << "  alpha_min: " << num(robot.limits.alpha_min) << "\n"
      << "  alpha_max: " << num(robot.limits.alpha_max) << "\n";
  return out.str();
}

void writeRobotYaml(const RobotParameters& robot, const std::string& path) {
  writeTextFileAtomically(path, robotYamlText(robot));
}

}  // namespace vine::io
