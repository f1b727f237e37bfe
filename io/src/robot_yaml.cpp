#include "vine/io/robot_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"

namespace vine::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Reads one YAML mapping strictly, remembering the line of every key for later messages.
class StrictMapReader {
 public:
  StrictMapReader(const YAML::Node& node, std::string path, const std::string& source,
                  std::map<std::string, int>& key_lines)
      : node_(node), path_(std::move(path)), source_(source), key_lines_(key_lines) {
    if (!node_.IsMap()) fail(node_, path_.empty() ? "the file must be a YAML mapping"
                                                  : "must be a mapping");
  }

  double number(const std::string& key) {
    const YAML::Node value = child(key);
    if (!value.IsScalar()) fail(value, qualified(key) + ": must be a number");
    const std::optional<double> parsed = parseYamlNumber(value.Scalar());
    if (!parsed) fail(value, qualified(key) + ": '" + value.Scalar() + "' is not a number");
    if (!std::isfinite(*parsed)) fail(value, qualified(key) + ": must be finite");
    return *parsed;
  }

  YAML::Node child(const std::string& key) {
    const YAML::Node value = node_[key];
    if (!value) fail(node_, "missing key '" + qualified(key) + "'");
    used_.insert(key);
    key_lines_[qualified(key)] = value.Mark().line + 1;
    return value;
  }

  std::string qualified(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  /// Call after reading every expected key: any other key is an error.
  void rejectUnknownKeys() const {
    for (const auto& entry : node_) {
      const std::string key = entry.first.as<std::string>();
      if (!used_.count(key)) fail(entry.first, "unknown key '" + qualified(key) + "'");
    }
  }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const {
    const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    throw InvalidInput(source_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " + message);
  }

 private:
  static std::optional<double> parseYamlNumber(const std::string& text) {
    if (text == ".nan" || text == ".NaN" || text == ".NAN") return std::nan("");
    if (text == ".inf" || text == "+.inf" || text == ".Inf") return HUGE_VAL;
    if (text == "-.inf" || text == "-.Inf") return -HUGE_VAL;
    return parseNumber(text);
  }

  YAML::Node node_;
  std::string path_;
  const std::string& source_;
  std::map<std::string, int>& key_lines_;
  std::set<std::string> used_;
};

RobotParameters readRobot(const YAML::Node& root, const std::string& source,
                          std::map<std::string, int>& key_lines) {
  RobotParameters robot;
  StrictMapReader top(root, "", source, key_lines);
  StrictMapReader backbone(top.child("backbone"), "backbone", source, key_lines);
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
    StrictMapReader spam(spams[i], "spams[" + std::to_string(i) + "]", source, key_lines);
    robot.spams[i].angle_rad = spam.number("angle_deg") * kPi / 180.0;
    robot.spams[i].equilibrium_length_m = spam.number("equilibrium_length_m");
    robot.spams[i].stiffness_per_kpa_n_per_m = spam.number("stiffness_per_kpa_n_per_m");
    spam.rejectUnknownKeys();
  }

  StrictMapReader limits(top.child("limits"), "limits", source, key_lines);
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
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InvalidInput(source + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  }
  std::map<std::string, int> key_lines;
  const RobotParameters robot = readRobot(root, source, key_lines);
  try {
    robot.validate();
  } catch (const InvalidInput& e) {
    // validate() names the key first ("spams[1].equilibrium_length_m: ..."): add its line.
    const std::string message = e.what();
    const std::string key = message.substr(0, message.find(':'));
    const auto line = key_lines.find(key);
    throw InvalidInput(source + (line != key_lines.end() ? ":" + std::to_string(line->second) : "") +
                       ": " + message);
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
