#include "vine/io/process_configs.hpp"

#include <sched.h>

#include <filesystem>
#include <initializer_list>

#include "vine/io/robot_yaml.hpp"
#include "vine/io/yaml_archive.hpp"
#include "vine/nodes/serial_valve_backend.hpp"

namespace vine::io {

/// A string that must be one of `allowed` (a backend's name).
struct OneOf {
  std::string& value;
  std::initializer_list<const char*> allowed;
};

void readScalar(StrictYamlMap& m, const std::string& key, OneOf v) {
  const std::string text = m.string(key);
  std::string list;
  for (const char* allowed : v.allowed) {
    if (text == allowed) {
      v.value = text;
      return;
    }
    list += std::string(list.empty() ? "" : ", ") + allowed;
  }
  m.failAt(key, "'" + text + "' is not one of " + list);
}
std::string writeScalar(const OneOf& v) { return writeScalar(v.value); }

template <typename Archive>
void describe(Archive& a, SerialConfig& s) {
  a.field("device", s.device);
  a.field("baud", s.baud);
}

// `bus: {key_file: PATH, freshness_window_ms: MS}`; the path relative to the config file.
template <typename Archive>
void describe(Archive& a, BusSecurityConfig& b) {
  a.field("key_file", b.key_file);
  a.field("freshness_window_ms", b.authentication.freshness_window_ms);
}

}  // namespace vine::io

namespace vine::nodes {

template <typename Archive>
void describe(Archive& a, PiGains& g) {
  a.field("kp_per_kpa", g.kp_per_kpa);
  a.field("ki_per_kpa_s", g.ki_per_kpa_s);
  a.field("integral_reset_kpa", g.integral_reset_kpa);
}

}  // namespace vine::nodes

namespace vine::io {

// config/valves.yaml: every key optional but robot (the limits come from the robot file).
template <typename Archive>
void describe(Archive& a, ValvesProcessConfig& v) {
  nodes::ValveControllerOptions& c = v.controller;
  a.required("robot", v.robot_path);
  a.field("backend", OneOf{v.backend, {"sim", "serial"}});
  a.field("serial", v.serial);
  a.field("bus", v.bus);
  a.field("loop_rate_hz", c.loop_rate_hz);
  a.field("realtime_priority", v.realtime_priority);
  a.field("lock_memory", v.lock_memory);
  a.field("cpu", v.cpu);
  a.field("state_rate_hz", c.state_rate_hz);
  a.field("watchdog", group([&](auto& watchdog) {
            watchdog.field("hold_after_ms", c.hold_after_ms);
            watchdog.field("vent_after_ms", c.vent_after_ms);
          }));
  a.field("sensor_timeout_ms", c.sensor_timeout_ms);
  a.field("overpressure_margin_kpa", c.overpressure_margin_kpa);
  a.field("main_tube_safe_kpa", c.main_tube_safe_kpa);
  a.field("spam_gains", c.spam_gains);
  a.field("main_tube_gains", c.main_tube_gains);
}

// config/imu.yaml: every key optional.
template <typename Archive>
void describe(Archive& a, ImuProcessConfig& i) {
  a.field("backend", OneOf{i.backend, {"sim", "bno055"}});
  a.field("serial", i.serial);
  a.field("bus", i.bus);
  a.field("publish_rate_hz", i.imu.publish_rate_hz);
  a.field("R_CameraImu_rpy_deg", i.imu.R_CameraImu_rpy_deg);
}

namespace {

void resolveKeyFile(const std::string& config_path, BusSecurityConfig& bus) {
  if (!bus.key_file.empty() && bus.key_file != "none") bus.key_file = resolveRelativeTo(config_path, bus.key_file);
}

void validate(const BusSecurityConfig& bus) {
  try {
    bus.authentication.validate();
  } catch (const InvalidInput&) {
    throw ConfigError("bus.freshness_window_ms", "must be finite and > 0");
  }
}

void validate(const ValvesProcessConfig& config) {
  validate(config.bus);
  if (config.realtime_priority < 0 || config.realtime_priority > 99) {
    throw ConfigError("realtime_priority", "must be in 0..99 (0: normal scheduling)");
  }
  if (config.cpu < -1 || config.cpu >= CPU_SETSIZE) throw ConfigError("cpu", "must be -1 (any) or a CPU number");
  config.controller.validate();
  if (config.backend == "serial") nodes::requireValveLinkFits(config.serial.baud, config.controller.loop_rate_hz);
}

}  // namespace

std::string resolveRelativeTo(const std::string& file, const std::string& relative) {
  const std::filesystem::path p(relative);
  if (p.is_absolute()) return relative;
  return (std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}

ValvesProcessConfig loadValvesConfig(const std::string& path) {
  YamlDocument document = YamlDocument::load(path);
  auto config = readYaml<ValvesProcessConfig>(document, Presence::kOptional);
  config.robot_path = resolveRelativeTo(path, config.robot_path);
  config.controller.limits = loadRobotYaml(config.robot_path).limits;
  resolveKeyFile(path, config.bus);
  document.validateWithLines([&] { validate(config); });
  return config;
}

ImuProcessConfig loadImuConfig(const std::string& path) {
  YamlDocument document = YamlDocument::load(path);
  auto config = readYaml<ImuProcessConfig>(document, Presence::kOptional);
  resolveKeyFile(path, config.bus);
  document.validateWithLines([&] {
    validate(config.bus);
    config.imu.validate();
  });
  return config;
}

std::string valvesYamlText(const ValvesProcessConfig& config) {
  const RobotLimits& limits = config.controller.limits;
  return yamlText(config) + "# limits from the robot file: max_pressure_kpa " + formatNumber(limits.max_pressure_kpa) +
         ", main tube [" + formatNumber(limits.main_tube_min_kpa) + ", " + formatNumber(limits.main_tube_max_kpa) +
         "] kPa\n";
}

std::string imuYamlText(const ImuProcessConfig& config) { return yamlText(config); }

}  // namespace vine::io
