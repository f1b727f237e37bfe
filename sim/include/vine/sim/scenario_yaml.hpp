#pragma once
// Simulator scenarios (config/scenarios/*.yaml) and the true robot's physics files
// (config/robots/*_physics.yaml): strict loading. Unknown keys are errors, required keys
// must be present, and every error names the file, the line and the key, e.g.
// "config/scenarios/x.yaml:12: growth.rate_per_s: must be finite and >= 0".
//
// The scenario names its other files by paths relative to its own folder: robot (the
// controller's model), truth (the true robot; both in the fixed robot-file schema), physics
// and camera (YAML or ViSP XML). The keys are documented in docs/simulator.md.
//
// This loader is its own target (vine::scenario_yaml) beside the simulator: it links vine::sim
// for the structs, vine::io for the strict YAML reader and the robot file, and vine::visp for
// the camera file; vine::sim itself reads no files.
#include <string>

#include "vine/sim/scenario.hpp"

namespace vine::sim {

/// Throws vine::InvalidInput (file:line: key: problem), including for the files it names.
sim::Scenario loadScenarioYaml(const std::string& path);

/// `source_name` stands in for the file name; relative paths resolve against `base_dir`.
sim::Scenario parseScenarioYaml(const std::string& text, const std::string& source_name,
                                const std::string& base_dir);


sim::RobotPhysics loadPhysicsYaml(const std::string& path);
/// A physics file's text that loadPhysicsYaml reads back to the same struct.
std::string physicsYamlText(const sim::RobotPhysics& physics);

/// A block of a scenario file ("scene:", "base_pose:", "noise:", "contact:", "camera_effects:"
/// and its keys) as the loader reads it back, for files written by programs (vine evaluate's
/// generator).
std::string scenarioBlockYaml(const sim::SceneSpec& scene);
std::string scenarioBlockYaml(const sim::BasePose& base_pose);
std::string scenarioBlockYaml(const sim::NoiseOptions& noise);
std::string scenarioBlockYaml(const sim::ContactOptions& contact);
std::string scenarioBlockYaml(const sim::CameraEffects& effects);
sim::RobotPhysics parsePhysicsYaml(const std::string& text, const std::string& source_name);

}  // namespace vine::sim
