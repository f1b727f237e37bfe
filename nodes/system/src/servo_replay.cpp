#include "vine/nodes/servo_replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>

#include "vine/io/numbers.hpp"

namespace vine::nodes {
namespace {

using Bytes = std::vector<std::uint8_t>;

/// Decodes with the checked decoder and files the raw bytes under key(message).
template <typename T, typename Key>
void index(const bus::LogEvent& e, std::map<std::int64_t, Bytes>& into, Key key, bus::ChannelCounters& counters) {
  if (auto m = bus::decodeChecked<T>(e.data.data(), e.data.size(), counters)) into[key(*m)] = e.data;
}

template <typename T>
void append(const bus::LogEvent& e, std::vector<Bytes>& into, bus::ChannelCounters& counters) {
  if (bus::decodeChecked<T>(e.data.data(), e.data.size(), counters)) into.push_back(e.data);
}

template <typename T>
void appendDecoded(const bus::LogEvent& e, std::vector<T>& into, bus::ChannelCounters& counters) {
  if (auto m = bus::decodeChecked<T>(e.data.data(), e.data.size(), counters)) into.push_back(*m);
}

bool servoChannel(const std::string& c) {
  namespace ch = bus::channels;
  for (const char* name : {ch::kFeature, ch::kImu, ch::kPressureState, ch::kGrowthState, ch::kDesignation,
                           ch::kWaypoints, ch::kServoStatus, ch::kPressureCommand}) {
    if (c == name) return true;
  }
  return false;
}

/// Feeds the servo the inputs one recorded status names, in the order a step sees them.
class InputFeeder {
 public:
  InputFeeder(const ServoLog& log, bus::MessageBus& bus, std::int64_t& missing) : log_(log), bus_(bus), missing_(missing) {}

  void feed(const vine_lcm::servo_status_t& s) {
    namespace ch = bus::channels;
    // Features by their frame's utime, not their sequence: a restarted tracker numbers from 1 again.
    feedKeyed(ch::kFeature, log_.features, s.feature_frame_utime, s.feature_sequence >= 0, last_feature_);
    feedKeyed(ch::kImu, log_.imu, s.imu_sequence, s.imu_sequence >= 0, last_imu_);
    feedKeyed(ch::kPressureState, log_.pressure_states, s.pressure_state_utime, s.pressure_state_utime != 0, last_pressure_);
    feedKeyed(ch::kGrowthState, log_.growth_states, s.growth_state_utime, s.growth_state_utime != 0, last_growth_);
    feedCounted(ch::kDesignation, log_.designations, s.designations_received, designations_fed_);
    feedCounted(ch::kWaypoints, log_.waypoint_lists, s.waypoint_lists_received, waypoint_lists_fed_);
  }

 private:
  void feedKeyed(const char* channel, const std::map<std::int64_t, Bytes>& messages, std::int64_t key, bool present,
                 std::optional<std::int64_t>& last) {
    if (!present || last == key) return;
    last = key;
    const auto it = messages.find(key);
    if (it == messages.end()) {
      ++missing_;
      return;
    }
    bus_.publishRaw(channel, it->second.data(), it->second.size());
  }

  void feedCounted(const char* channel, const std::vector<Bytes>& messages, std::int32_t count, std::int32_t& fed) {
    for (; fed < count; ++fed) {
      if (static_cast<std::size_t>(fed) >= messages.size()) {
        ++missing_;
        continue;
      }
      const Bytes& m = messages[static_cast<std::size_t>(fed)];
      bus_.publishRaw(channel, m.data(), m.size());
    }
  }

  const ServoLog& log_;
  bus::MessageBus& bus_;
  std::int64_t& missing_;
  std::optional<std::int64_t> last_feature_, last_imu_, last_pressure_, last_growth_;
  std::int32_t designations_fed_ = 0, waypoint_lists_fed_ = 0;
};

servo::OperatorCommand operatorCommand(std::int8_t code) {
  return static_cast<servo::OperatorCommand>(code);  // numbering checked by message_checks
}

/// First divergence between two values, or nothing.
void check(std::optional<Divergence>& first, std::int64_t utime, const char* channel, const std::string& field,
           double recorded, double replayed, double tolerance) {
  if (first) return;
  if (std::abs(recorded - replayed) <= tolerance) return;
  first = Divergence{utime, channel, field, recorded, replayed};
}

std::optional<Divergence> compareCommands(const ServoLog& log, const ReplayResult& replay, double tolerance_kpa) {
  std::set<std::int64_t> servo_sequences;
  for (const vine_lcm::servo_status_t& s : log.statuses) {
    if (s.command_sequence > 0) servo_sequences.insert(s.command_sequence);
  }
  std::map<std::int64_t, const vine_lcm::pressure_command_t*> replayed;
  for (const vine_lcm::pressure_command_t& c : replay.commands) replayed[c.sequence] = &c;
  const char* channel = bus::channels::kPressureCommand;
  std::optional<Divergence> first;
  for (const vine_lcm::pressure_command_t& r : log.commands) {
    if (!servo_sequences.count(r.sequence)) continue;
    const auto it = replayed.find(r.sequence);
    if (it == replayed.end()) return Divergence{r.utime, channel, "sequence (not replayed)", double(r.sequence), -1.0};
    const vine_lcm::pressure_command_t& p = *it->second;
    check(first, r.utime, channel, "utime", double(r.utime), double(p.utime), 0.0);
    check(first, r.utime, channel, "answered_frame_utime", double(r.answered_frame_utime), double(p.answered_frame_utime), 0.0);
    for (int i = 0; i < 3; ++i) {
      check(first, r.utime, channel, "spam_pressure_kpa[" + std::to_string(i) + "]", r.spam_pressure_kpa[i],
            p.spam_pressure_kpa[i], tolerance_kpa);
    }
    check(first, r.utime, channel, "main_tube_pressure_kpa", r.main_tube_pressure_kpa, p.main_tube_pressure_kpa, tolerance_kpa);
    if (first) return first;
  }
  return std::nullopt;
}

std::optional<Divergence> compareStatuses(const ServoLog& log, const ReplayResult& replay, double tolerance_kpa) {
  const char* channel = bus::channels::kServoStatus;
  std::optional<Divergence> first;
  for (std::size_t k = 0; k < log.statuses.size() && !first; ++k) {
    const vine_lcm::servo_status_t& r = log.statuses[k];
    if (k >= replay.statuses.size()) return Divergence{r.utime, channel, "utime (not replayed)", double(r.utime), -1.0};
    const vine_lcm::servo_status_t& p = replay.statuses[k];
    check(first, r.utime, channel, "utime", double(r.utime), double(p.utime), 0.0);
    check(first, r.utime, channel, "state", r.state, p.state, 0.0);
    check(first, r.utime, channel, "command_sequence", double(r.command_sequence), double(p.command_sequence), 0.0);
    for (int i = 0; i < 3; ++i) {
      check(first, r.utime, channel, "commanded_spam_pressure_kpa[" + std::to_string(i) + "]",
            r.commanded_spam_pressure_kpa[i], p.commanded_spam_pressure_kpa[i], tolerance_kpa);
    }
  }
  return first;
}

/// A logger started after the servo misses its first steps: the fresh servo numbers its
/// commands from 1, the log from later. Continue the log's numbering (the steps before an
/// idle servo's first recorded one were idle too, so nothing else carries over).
void continueNumbering(const ServoLog& log, ReplayResult& result) {
  if (log.statuses.empty() || result.statuses.empty()) return;
  const std::int64_t offset = log.statuses.front().command_sequence - result.statuses.front().command_sequence;
  if (offset <= 0) return;
  result.starts_mid_run = true;
  for (vine_lcm::pressure_command_t& c : result.commands) c.sequence += offset;
  for (vine_lcm::servo_status_t& s : result.statuses) s.command_sequence += offset;
}

}  // namespace

ServoLog readServoLog(const std::string& path) {
  namespace ch = bus::channels;
  ServoLog log;
  bus::LcmLogReader reader(path);
  bus::LogEvent e;
  bus::ChannelCounters counters;
  while (reader.next(e, servoChannel)) {
    ++log.events;
    if (e.channel == ch::kFeature) {
      index<vine_lcm::image_feature_t>(e, log.features, [](const auto& m) { return m.frame_utime; }, counters);
    } else if (e.channel == ch::kImu) {
      index<vine_lcm::imu_t>(e, log.imu, [](const auto& m) { return m.sequence; }, counters);
    } else if (e.channel == ch::kPressureState) {
      index<vine_lcm::pressure_state_t>(e, log.pressure_states, [](const auto& m) { return m.utime; }, counters);
    } else if (e.channel == ch::kGrowthState) {
      index<vine_lcm::growth_state_t>(e, log.growth_states, [](const auto& m) { return m.utime; }, counters);
    } else if (e.channel == ch::kDesignation) {
      append<vine_lcm::designation_t>(e, log.designations, counters);
    } else if (e.channel == ch::kWaypoints) {
      append<vine_lcm::waypoint_list_t>(e, log.waypoint_lists, counters);
    } else if (e.channel == ch::kServoStatus) {
      appendDecoded(e, log.statuses, counters);
    } else if (e.channel == ch::kPressureCommand) {
      appendDecoded(e, log.commands, counters);
    }
  }
  std::stable_sort(log.statuses.begin(), log.statuses.end(),
                   [](const auto& a, const auto& b) { return a.utime < b.utime; });
  log.dropped = counters.dropped();
  log.defect = reader.defect();
  return log;
}

ReplayResult replayServo(const ServoLog& log, const ServoNodeOptions& options, const RobotParameters& robot,
                         const KannalaBrandtCamera& camera) {
  const auto wall_start = std::chrono::steady_clock::now();
  ReplayResult result;
  bus::InMemoryBus bus;
  ServoNode node(options, robot, camera, bus);
  namespace ch = bus::channels;
  bus::Subscription<vine_lcm::pressure_command_t> commands(
      bus, ch::kPressureCommand, [&](const vine_lcm::pressure_command_t& c) { result.commands.push_back(c); });
  bus::Subscription<vine_lcm::servo_status_t> statuses(
      bus, ch::kServoStatus, [&](const vine_lcm::servo_status_t& s) { result.statuses.push_back(s); });
  bus::Subscription<vine_lcm::jacobian_calibration_t> calibrations(
      bus, ch::kJacobianCalibration, [&](const vine_lcm::jacobian_calibration_t& c) { result.calibrations.push_back(c); });
  InputFeeder feeder(log, bus, result.missing_inputs);
  result.statuses.reserve(log.statuses.size());
  for (std::size_t k = 0; k < log.statuses.size(); ++k) {
    const vine_lcm::servo_status_t& s = log.statuses[k];
    if (k > 0) result.missing_steps += std::max<std::int64_t>(0, s.command_sequence - log.statuses[k - 1].command_sequence - 1);
    feeder.feed(s);
    bus.dispatch(0);
    node.command(operatorCommand(s.operator_command));
    node.step(s.utime);
    bus.dispatch(0);
    ++result.steps;
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  continueNumbering(log, result);
  return result;
}

std::optional<Divergence> compareReplay(const ServoLog& log, const ReplayResult& replay, double tolerance_kpa) {
  std::optional<Divergence> a = compareCommands(log, replay, tolerance_kpa);
  std::optional<Divergence> b = compareStatuses(log, replay, tolerance_kpa);
  if (a && b) return b->utime < a->utime ? b : a;
  return a ? a : b;
}

std::string Divergence::describe() const {
  std::ostringstream out;
  out << "first divergence at utime " << utime << " us on " << channel << ": " << field << " recorded "
      << io::formatNumber(recorded) << ", replayed " << io::formatNumber(replayed);
  return out.str();
}

}  // namespace vine::nodes
