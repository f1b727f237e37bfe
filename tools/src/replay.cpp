#include "vine/tools/replay.hpp"

#include <algorithm>
#include <filesystem>

#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/nodes/lockstep_system.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::tools {
namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string commandsCsv(const std::vector<vine_lcm::pressure_command_t>& commands) {
  std::string text = "utime,sequence,answered_frame_utime,p1_kpa,p2_kpa,p3_kpa,main_tube_kpa\n";
  for (const vine_lcm::pressure_command_t& c : commands) {
    text += std::to_string(c.utime) + "," + std::to_string(c.sequence) + "," + std::to_string(c.answered_frame_utime);
    for (double p : c.spam_pressure_kpa) text += "," + io::formatNumber(p);
    text += "," + io::formatNumber(c.main_tube_pressure_kpa) + "\n";
  }
  return text;
}

template <typename T>
void record(std::vector<nodes::RecordedMessage>& out, const char* channel, const T& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  out.push_back({m.utime, channel, std::move(bytes)});
}

/// The replayed outputs (commands, statuses, calibrations) as an LCM log, in time order.
void writeReplayLog(const nodes::ReplayResult& r, const std::string& path) {
  std::vector<nodes::RecordedMessage> messages;
  for (const auto& c : r.commands) record(messages, bus::channels::kPressureCommand, c);
  for (const auto& s : r.statuses) record(messages, bus::channels::kServoStatus, s);
  for (const auto& c : r.calibrations) record(messages, bus::channels::kJacobianCalibration, c);
  std::stable_sort(messages.begin(), messages.end(), [](const auto& a, const auto& b) { return a.utime < b.utime; });
  const std::string temporary = path + ".partial";
  nodes::writeLcmLog(messages, temporary);
  std::filesystem::rename(temporary, path);
}

void writeOutput(const nodes::ReplayResult& r, const std::string& path) {
  if (path.empty()) return;
  if (endsWith(path, ".lcmlog")) {
    writeReplayLog(r, path);
  } else {
    io::writeTextFileAtomically(path, commandsCsv(r.commands));
  }
}

}  // namespace

ReplayRun runReplay(const ReplayOptions& o) {
  if (!(o.tolerance_kpa >= 0.0)) throw InvalidInput("--tolerance: must be >= 0");
  const RobotParameters robot = io::loadRobotYaml(o.robot_path);
  nodes::ServoNodeOptions options;
  options.servo = io::loadServoYaml(o.servo_config_path, robot);
  options.main_tube_kpa = o.main_tube_kpa;
  options.validate(robot);
  const KannalaBrandtCamera camera = visp::loadCameraYaml(o.camera_path);
  const nodes::ServoLog log = nodes::readServoLog(o.log_path);
  if (log.statuses.empty() && !log.defect) {
    throw InvalidInput(o.log_path + ": no " + bus::channels::kServoStatus + " messages: nothing to replay");
  }
  const nodes::ReplayResult replay = nodes::replayServo(log, options, robot, camera);
  nlohmann::json json = {{"log", o.log_path},
                         {"events", log.events},
                         {"steps", replay.steps},
                         {"commands", replay.commands.size()},
                         {"recorded_commands", log.commands.size()},
                         {"missing_inputs", replay.missing_inputs},
                         {"starts_mid_run", replay.starts_mid_run},
                         {"missing_steps", replay.missing_steps},
                         {"dropped", log.dropped},
                         {"wall_s", replay.wall_s},
                         {"steps_per_s", replay.wall_s > 0.0 ? replay.steps / replay.wall_s : 0.0}};
  std::optional<nodes::Divergence> divergence;
  if (o.compare) {
    divergence = nodes::compareReplay(log, replay, o.tolerance_kpa);
    json["divergence"] = divergence ? nlohmann::json{{"utime", divergence->utime}, {"channel", divergence->channel},
                                                     {"field", divergence->field}, {"recorded", divergence->recorded},
                                                     {"replayed", divergence->replayed}}
                                    : nlohmann::json(nullptr);
  }
  if (log.defect) json["defect"] = {{"offset", log.defect->offset}, {"what", log.defect->what}};
  const bool refused = log.defect && !log.defect->truncated_tail && !o.accept_truncated;
  if (!refused) writeOutput(replay, o.output_path);
  return {std::move(json), log.defect, log.events, std::move(divergence)};
}

}  // namespace vine::tools
