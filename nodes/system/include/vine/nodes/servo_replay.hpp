#pragma once
// Replay of a recorded LCM log through the servo node: the servo's input messages
// (features, IMU, pressure states, growth states, designations, waypoint lists) are fed to a
// fresh ServoNode over an in-memory bus, stepped at the `now` of every servo_status_t in the
// log, with exactly the inputs that status says were the newest (by sequence number or
// utime, so the logger's order does not matter), and the operator command it applied. No
// clock: as fast as the servo runs. The node publishes what it would have sent; compare()
// checks that against the commands and statuses recorded in the log.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vine/bus/lcm_log.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/nodes/servo_node.hpp"

namespace vine::nodes {

/// The servo-relevant content of a log: raw input messages indexed the way servo_status_t
/// names them, and the recorded outputs. Malformed messages are dropped and counted.
struct ServoLog {
  std::map<std::int64_t, std::vector<std::uint8_t>> features;        // by frame utime (unique across tracker restarts)
  std::map<std::int64_t, std::vector<std::uint8_t>> imu;             // by sequence
  std::map<std::int64_t, std::vector<std::uint8_t>> pressure_states; // by utime
  std::map<std::int64_t, std::vector<std::uint8_t>> growth_states;   // by utime
  std::vector<std::vector<std::uint8_t>> designations;               // in log order
  std::vector<std::vector<std::uint8_t>> waypoint_lists;             // in log order
  std::vector<vine_lcm::servo_status_t> statuses;                    // the steps, by utime
  std::vector<vine_lcm::pressure_command_t> commands;                // recorded commands
  std::int64_t events = 0;
  std::int64_t dropped = 0;          // malformed or invalid messages on these channels
  std::optional<bus::LogDefect> defect;  // where reading stopped early
};

/// Reads the log (strictly: bus::LcmLogReader); throws vine::InvalidInput if it cannot be
/// opened. A defect stops reading: what came before it is kept and `defect` says where.
ServoLog readServoLog(const std::string& path);

struct ReplayResult {
  std::vector<vine_lcm::pressure_command_t> commands;  // what the servo would have sent
  std::vector<vine_lcm::servo_status_t> statuses;
  std::vector<vine_lcm::jacobian_calibration_t> calibrations;
  std::int64_t steps = 0;
  std::int64_t missing_inputs = 0;   // a status named a message the log does not have
  /// The log starts after the servo did (its first status names command k > 1): the replayed
  /// numbering continues the log's (the servo's earlier steps are not in the log; exact if
  /// it was idle then, as before any designation).
  bool starts_mid_run = false;
  /// Steps whose status the log lacks (gaps in the statuses' command sequence: the servo
  /// commands every step); the replay skips them and is then not exact.
  std::int64_t missing_steps = 0;
  double wall_s = 0.0;
};

ReplayResult replayServo(const ServoLog& log, const ServoNodeOptions& options, const RobotParameters& robot,
                         const KannalaBrandtCamera& camera);

struct Divergence {
  std::int64_t utime = 0;
  std::string channel;
  std::string field;
  double recorded = 0.0;
  double replayed = 0.0;
  std::string describe() const;
};

/// The first divergence by time between the recorded and the replayed servo outputs: the
/// commands (matched by sequence; every field; pressures within tolerance_kpa) and the
/// statuses (state, command sequence, commanded pressures within tolerance_kpa). Only the
/// recorded commands some status names are the servo's (an operator tool may share the
/// channel). nullopt: they agree.
std::optional<Divergence> compareReplay(const ServoLog& log, const ReplayResult& replay, double tolerance_kpa);

}  // namespace vine::nodes
