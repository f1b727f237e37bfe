#include "vine/app/node_configs.hpp"

#include <sched.h>

#include <filesystem>
#include <sstream>

#include "vine/demand.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/strict_yaml.hpp"
#include "vine/nodes/serial_valve_backend.hpp"

namespace vine::app {
namespace {

void readSerial(io::StrictYamlMap& parent, SerialConfig& serial) {
  if (!parent.has("serial")) return;
  io::StrictYamlMap map = parent.map("serial");
  map.read("device", serial.device);
  map.read("baud", serial.baud);
  map.rejectUnknownKeys();
}

// `bus: {key_file: PATH, freshness_window_ms: MS}`; the path relative to the config file.
void readBusSecurity(io::StrictYamlMap& parent, const std::string& config_path, BusSecurityConfig& bus) {
  if (!parent.has("bus")) return;
  io::StrictYamlMap map = parent.map("bus");
  map.read("key_file", bus.key_file);
  if (!bus.key_file.empty() && bus.key_file != "none") bus.key_file = resolveRelativeTo(config_path, bus.key_file);
  map.read("freshness_window_ms", bus.authentication.freshness_window_ms);
  try {
    bus.authentication.validate();
  } catch (const InvalidInput&) {
    map.fail(map.node()["freshness_window_ms"], map.qualified("freshness_window_ms") + ": must be finite and > 0");
  }
  map.rejectUnknownKeys();
}

std::string busYaml(const BusSecurityConfig& bus) {
  return "bus: {key_file: \"" + bus.key_file + "\", freshness_window_ms: " +
         io::formatNumber(bus.authentication.freshness_window_ms) + "}\n";
}

void readGains(io::StrictYamlMap& parent, const std::string& key, nodes::PiGains& gains) {
  if (!parent.has(key)) return;
  io::StrictYamlMap map = parent.map(key);
  map.read("kp_per_kpa", gains.kp_per_kpa);
  map.read("ki_per_kpa_s", gains.ki_per_kpa_s);
  map.read("integral_reset_kpa", gains.integral_reset_kpa);
  map.rejectUnknownKeys();
}

void requireOneOf(io::StrictYamlMap& map, const std::string& key, const std::string& value,
                  std::initializer_list<const char*> allowed) {
  std::string list;
  for (const char* a : allowed) {
    if (value == a) return;
    list += std::string(list.empty() ? "" : ", ") + a;
  }
  map.fail(map.node()[key], map.qualified(key) + ": '" + value + "' is not one of " + list);
}

std::string num(double v) { return io::formatNumber(v); }

}  // namespace

std::string resolveRelativeTo(const std::string& file, const std::string& relative) {
  const std::filesystem::path p(relative);
  if (p.is_absolute()) return relative;
  return (std::filesystem::path(file).parent_path() / p).lexically_normal().string();
}

ValvesProcessConfig loadValvesConfig(const std::string& path) {
  io::YamlDocument document = io::YamlDocument::load(path);
  io::StrictYamlMap root = io::StrictYamlMap::root(document);
  ValvesProcessConfig config;
  config.robot_path = resolveRelativeTo(path, root.string("robot"));
  config.controller.limits = io::loadRobotYaml(config.robot_path).limits;
  root.read("backend", config.backend);
  requireOneOf(root, "backend", config.backend, {"sim", "serial"});
  readSerial(root, config.serial);
  readBusSecurity(root, path, config.bus);
  nodes::ValveControllerOptions& c = config.controller;
  root.read("loop_rate_hz", c.loop_rate_hz);
  root.read("realtime_priority", config.realtime_priority);
  if (config.realtime_priority < 0 || config.realtime_priority > 99) {
    root.fail(root.node()["realtime_priority"], "realtime_priority: must be in 0..99 (0: normal scheduling)");
  }
  root.read("lock_memory", config.lock_memory);
  root.read("cpu", config.cpu);
  if (config.cpu < -1 || config.cpu >= CPU_SETSIZE) root.fail(root.node()["cpu"], "cpu: must be -1 (any) or a CPU number");
  root.read("state_rate_hz", c.state_rate_hz);
  if (root.has("watchdog")) {
    io::StrictYamlMap watchdog = root.map("watchdog");
    watchdog.read("hold_after_ms", c.hold_after_ms);
    watchdog.read("vent_after_ms", c.vent_after_ms);
    watchdog.rejectUnknownKeys();
  }
  root.read("sensor_timeout_ms", c.sensor_timeout_ms);
  root.read("overpressure_margin_kpa", c.overpressure_margin_kpa);
  root.read("main_tube_safe_kpa", c.main_tube_safe_kpa);
  readGains(root, "spam_gains", c.spam_gains);
  readGains(root, "main_tube_gains", c.main_tube_gains);
  root.rejectUnknownKeys();
  try {
    c.validate();
    if (config.backend == "serial") nodes::requireValveLinkFits(config.serial.baud, c.loop_rate_hz);
  } catch (const InvalidInput& e) {
    document.rethrowWithLocation(e);
  }
  return config;
}

ImuProcessConfig loadImuConfig(const std::string& path) {
  io::YamlDocument document = io::YamlDocument::load(path);
  io::StrictYamlMap root = io::StrictYamlMap::root(document);
  ImuProcessConfig config;
  root.read("backend", config.backend);
  requireOneOf(root, "backend", config.backend, {"sim", "bno055"});
  readSerial(root, config.serial);
  readBusSecurity(root, path, config.bus);
  root.read("publish_rate_hz", config.imu.publish_rate_hz);
  if (root.has("R_CameraImu_rpy_deg")) {
    const std::vector<double> rpy = root.numbers("R_CameraImu_rpy_deg", 3);
    config.imu.R_CameraImu_rpy_deg = Eigen::Vector3d(rpy[0], rpy[1], rpy[2]);
  }
  root.rejectUnknownKeys();
  try {
    config.imu.validate();
  } catch (const InvalidInput& e) {
    document.rethrowWithLocation(e);
  }
  return config;
}

std::string effectiveYaml(const ValvesProcessConfig& config) {
  const nodes::ValveControllerOptions& c = config.controller;
  std::ostringstream out;
  out << "robot: " << config.robot_path << "\nbackend: " << config.backend << "\nserial: {device: "
      << config.serial.device << ", baud: " << config.serial.baud << "}\nloop_rate_hz: " << num(c.loop_rate_hz)
      << "\nrealtime_priority: " << config.realtime_priority << "\nlock_memory: " << (config.lock_memory ? "true" : "false")
      << "\ncpu: " << config.cpu << "\n" << busYaml(config.bus) << "state_rate_hz: " << num(c.state_rate_hz) << "\nwatchdog: {hold_after_ms: " << num(c.hold_after_ms)
      << ", vent_after_ms: " << num(c.vent_after_ms) << "}\nsensor_timeout_ms: " << num(c.sensor_timeout_ms)
      << "\noverpressure_margin_kpa: " << num(c.overpressure_margin_kpa)
      << "\nmain_tube_safe_kpa: " << num(c.main_tube_safe_kpa) << "\nspam_gains: {kp_per_kpa: "
      << num(c.spam_gains.kp_per_kpa) << ", ki_per_kpa_s: " << num(c.spam_gains.ki_per_kpa_s)
      << ", integral_reset_kpa: " << num(c.spam_gains.integral_reset_kpa)
      << "}\nmain_tube_gains: {kp_per_kpa: " << num(c.main_tube_gains.kp_per_kpa)
      << ", ki_per_kpa_s: " << num(c.main_tube_gains.ki_per_kpa_s)
      << ", integral_reset_kpa: " << num(c.main_tube_gains.integral_reset_kpa) << "}\n# limits from the robot file: "
      << "max_pressure_kpa " << num(c.limits.max_pressure_kpa) << ", main tube [" << num(c.limits.main_tube_min_kpa)
      << ", " << num(c.limits.main_tube_max_kpa) << "] kPa\n";
  return out.str();
}

std::string effectiveYaml(const ImuProcessConfig& config) {
  std::ostringstream out;
  const Eigen::Vector3d& r = config.imu.R_CameraImu_rpy_deg;
  out << "backend: " << config.backend << "\nserial: {device: " << config.serial.device
      << ", baud: " << config.serial.baud << "}\n" << busYaml(config.bus) << "publish_rate_hz: " << num(config.imu.publish_rate_hz)
      << "\nR_CameraImu_rpy_deg: [" << num(r[0]) << ", " << num(r[1]) << ", " << num(r[2]) << "]\n";
  return out.str();
}

}  // namespace vine::app
