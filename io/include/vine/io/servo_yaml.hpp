#pragma once
// Servo options files (config/servo.yaml schema): every key optional (absent keys keep the
// in-class defaults of vine::servo::ServoOptions), unknown keys are errors, angles in degrees
// (converted to the options' radians), and every error names the file, the line and the key,
// e.g. "config/servo.yaml:12: gains.kd_tuned: must be finite and >= 0 (...)".
#include <string>
#include <vector>

#include "vine/robot_parameters.hpp"
#include "vine/servo/servo_controller.hpp"

namespace vine::io {

/// `robot` is needed to validate (calibration.delta_kpa <= limits.max_pressure_kpa).
servo::ServoOptions parseServoYaml(const std::string& text, const std::string& source_name,
                                   const RobotParameters& robot);
servo::ServoOptions loadServoYaml(const std::string& path, const RobotParameters& robot);

/// Every option as YAML (the start-up echo); parses back to the same options.
std::string servoYamlText(const servo::ServoOptions& options);

/// Every dotted key of the file ("gains.kd_tuned"), from the same description.
std::vector<std::string> servoYamlKeys();

}  // namespace vine::io
