// Robot files: strict loading (every key required, unknown keys rejected, file:line: key in
// every message) and exact round trip through the writer.
#include <gtest/gtest.h>

#include <string>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"

namespace vine::io {
namespace {

std::string paperRobotText() { return readTextFile(VINE_SOURCE_DIR "/config/robot.yaml"); }

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// The message of the InvalidInput that parsing `text` throws ("" if none).
std::string errorOf(const std::string& text) {
  try {
    parseRobotYaml(text, "robot.yaml");
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(RobotYaml, ShippedRobotLoadsAsThePaperDefault) {
  const RobotParameters robot = loadRobotYaml(VINE_SOURCE_DIR "/config/robot.yaml");
  const RobotParameters expected = RobotParameters::paperDefault();
  EXPECT_EQ(robot.backbone.equilibrium_length_m, expected.backbone.equilibrium_length_m);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(robot.spams[i].angle_rad, expected.spams[i].angle_rad, 1e-15);
  }
  EXPECT_EQ(robot.limits.max_pressure_kpa, 13.8);
}

TEST(RobotYaml, RoundTripIsExact) {
  RobotParameters robot = RobotParameters::paperDefault();
  robot.backbone.bending_stiffness_nm_per_rad = 0.1 + 1e-17 * 3;
  robot.spams[2].stiffness_per_kpa_n_per_m = 1.0 / 3.0;
  const RobotParameters back = parseRobotYaml(robotYamlText(robot), "round-trip");
  EXPECT_EQ(back.backbone.bending_stiffness_nm_per_rad, robot.backbone.bending_stiffness_nm_per_rad);
  EXPECT_EQ(back.spams[2].stiffness_per_kpa_n_per_m, robot.spams[2].stiffness_per_kpa_n_per_m);
}

struct BadCase {
  const char* from;
  const char* to;
  const char* expected_in_message;
};

TEST(RobotYaml, BadValuesNameFileLineAndKey) {
  const BadCase cases[] = {
      {"  axial_stiffness_n_per_m: 500.0", "", "robot.yaml:8: missing key 'backbone.axial_stiffness_n_per_m'"},
      {"  diameter_m: 0.048", "  diameter_m: 0.048\n  colour: red", "robot.yaml:9: unknown key 'backbone.colour'"},
      {"  axial_stiffness_n_per_m: 500.0", "  axial_stifness_n_per_m: 500.0",
       "robot.yaml:10: missing key 'backbone.axial_stiffness_n_per_m': unknown key 'backbone.axial_stifness_n_per_m' "
       "instead (did you mean 'axial_stiffness_n_per_m'?)"},
      {"axial_stiffness_n_per_m: 500.0", "axial_stiffness_n_per_m: -500.0", "robot.yaml:10: backbone.axial_stiffness_n_per_m: must be finite and > 0"},
      {"bending_stiffness_nm_per_rad: 0.045", "bending_stiffness_nm_per_rad: 0", "robot.yaml:11: backbone.bending_stiffness_nm_per_rad: must be finite and > 0"},
      {"diameter_m: 0.048", "diameter_m: .nan", "robot.yaml:8: backbone.diameter_m: must be finite"},
      {"diameter_m: 0.048", "diameter_m: wide", "robot.yaml:8: backbone.diameter_m: 'wide' is not a number"},
      {"{angle_deg: 210.0, equilibrium_length_m: 0.357", "{angle_deg: 210.0, equilibrium_length_m: 0.42", "robot.yaml:14: spams[1].equilibrium_length_m: must be < backbone.equilibrium_length_m"},
      {"  - {angle_deg: 330.0, equilibrium_length_m: 0.357, stiffness_per_kpa_n_per_m: 15.0}\n", "", "spams: must be a list of exactly 3 sPAMs (found 2)"},
      {"  alpha_max: 1.0", "  alpha_max: 0.01", "limits.alpha_max: must be >= limits.alpha_min"},
  };
  for (const BadCase& c : cases) {
    const std::string message = errorOf(replaced(paperRobotText(), c.from, c.to));
    EXPECT_NE(message.find(c.expected_in_message), std::string::npos)
        << "got: '" << message << "'\nexpected to contain: '" << c.expected_in_message << "'";
  }
}

TEST(RobotYaml, SyntaxErrorAndMissingFileAreReported) {
  EXPECT_NE(errorOf("backbone: [1, 2").find("robot.yaml:"), std::string::npos);
  EXPECT_NE(errorOf("- 1\n- 2\n").find("the file must be a YAML mapping"), std::string::npos);
  try {
    loadRobotYaml("/nonexistent/robot.yaml");
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.yaml: cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace vine::io
