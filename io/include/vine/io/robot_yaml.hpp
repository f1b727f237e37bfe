#pragma once
// Robot files (config/robot.yaml schema): strict loading and writing.
// Every key is required, unknown keys are errors, and every error names the file, the line
// and the key, e.g. "config/robot.yaml:7: spams[1].equilibrium_length_m: must be < ...".
#include <string>

#include "vine/robot_parameters.hpp"

namespace vine::io {

/// Throws vine::InvalidInput (file, line, key) on any missing, unknown, non-numeric,
/// non-finite or invalid value (RobotParameters::validate()).
RobotParameters loadRobotYaml(const std::string& path);

/// Parses YAML text; `source_name` is used in error messages in place of a file name.
RobotParameters parseRobotYaml(const std::string& text, const std::string& source_name);

/// The robot file as YAML text, every number with round-trip precision.
std::string robotYamlText(const RobotParameters& robot);

/// Writes atomically (temporary file + rename): a failure leaves no partial file.
void writeRobotYaml(const RobotParameters& robot, const std::string& path);

}  // namespace vine::io
