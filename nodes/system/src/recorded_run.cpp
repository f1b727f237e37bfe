#include "vine/nodes/recorded_run.hpp"

#include <algorithm>
#include <iostream>

#include "vine/bus/lcm_log.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"

namespace vine::nodes {
namespace {

namespace ch = bus::channels;

struct Accumulator {
  explicit Accumulator(const sim::Scenario& s) : scenario(s) {
    for (const sim::TargetSpec& t : s.targets) summary.targets.push_back({t.name});
    reached_us.assign(s.targets.size(), -1);
  }

  void truth(const vine_lcm::sim_truth_t& m) {
    if (first_truth_us < 0) first_truth_us = m.utime;
    last_truth_us = m.utime;
    const Eigen::Vector3d tip(m.tip_position_m[0], m.tip_position_m[1], m.tip_position_m[2]);
    for (std::size_t i = 0; i < summary.targets.size(); ++i) {
      TargetOutcome& t = summary.targets[i];
      const double distance_m = (tip - scenario.targets[i].position_m).norm();  // Base frame
      t.closest_approach_m = std::min(t.closest_approach_m, distance_m);
      if (!t.reached && distance_m <= scenario.targets[i].reach_radius_m) {
        t.reached = true;
        reached_us[i] = m.utime;  // time_s in finish(): scenario time, as LockstepSystem's
      }
    }
  }

  void calibration(const vine_lcm::jacobian_calibration_t& m) {
    summary.calibration_ok = m.ok;
    summary.calibration_failure = m.ok ? "" : m.status;
    ++summary.calibration_attempts;
    if (calibration_us < 0) calibration_us = m.utime;  // the first outcome starts the scenario
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 3; ++c) summary.calibrated_jacobian(r, c) = m.image_jacobian[r][c];
    }
  }

  void add(const RecordedMessage& r) {
    ++summary.messages_per_channel[r.channel];
    const std::uint8_t* data = r.bytes.data();
    const std::size_t size = r.bytes.size();
    if (r.channel == ch::kSimTruth) {
      if (auto m = bus::decodeChecked<vine_lcm::sim_truth_t>(data, size, counters)) truth(*m);
    } else if (r.channel == ch::kServoStatus) {
      if (auto m = bus::decodeChecked<vine_lcm::servo_status_t>(data, size, counters)) {
        summary.final_angular_error_deg = m->angular_error_deg;
        summary.final_pixel_error_px = m->pixel_error_px;
      }
    } else if (r.channel == ch::kPressureState) {
      if (auto m = bus::decodeChecked<vine_lcm::pressure_state_t>(data, size, counters)) {
        for (double p : m->setpoint_spam_pressure_kpa) summary.max_pressure_kpa = std::max(summary.max_pressure_kpa, p);
      }
    } else if (r.channel == ch::kJacobianCalibration) {
      if (auto m = bus::decodeChecked<vine_lcm::jacobian_calibration_t>(data, size, counters)) calibration(*m);
    } else if (r.channel == ch::kHealth) {
      if (auto m = bus::decodeChecked<vine_lcm::process_health_t>(data, size, counters)) {
        summary.drops_per_channel[m->process] = m->messages_dropped;
      }
    }
  }

  RunSummary finish() {
    if (calibration_us > 0 && first_truth_us >= 0) summary.calibration_s = (calibration_us - first_truth_us) * 1e-6;
    // The scenario's clock starts when the simulator is released by the calibration result.
    const std::int64_t scenario_start_us = calibration_us > 0 ? calibration_us : first_truth_us;
    for (std::size_t i = 0; i < summary.targets.size(); ++i) {
      if (reached_us[i] >= 0) summary.targets[i].time_s = (reached_us[i] - scenario_start_us) * 1e-6;
    }
    if (first_truth_us >= 0) summary.simulated_s = (last_truth_us - first_truth_us) * 1e-6;
    summary.drops_per_channel["log"] = counters.dropped();
    return summary;
  }

  const sim::Scenario& scenario;
  RunSummary summary;
  bus::ChannelCounters counters;
  std::vector<std::int64_t> reached_us;  // per target, -1: not reached
  std::int64_t first_truth_us = -1, last_truth_us = -1, calibration_us = -1;
};

}  // namespace

std::vector<RecordedMessage> readLcmLog(const std::string& path, const std::set<std::string>& skip) {
  bus::LcmLogReader log(path);  // strict: stops at the first defect (lcm-logger stopped mid-event)
  std::vector<RecordedMessage> messages;
  bus::LogEvent e;
  while (log.next(e, [&](const std::string& channel) { return skip.count(channel) == 0; })) {
    if (skip.count(e.channel) != 0) continue;
    messages.push_back({e.utime, e.channel, std::move(e.data)});
  }
  if (log.defect()) std::cerr << bus::describeDefect(path, *log.defect()) << " (the events before it are used)" << std::endl;
  return messages;
}

RunSummary summarizeRecording(const std::vector<RecordedMessage>& messages, const sim::Scenario& scenario) {
  Accumulator accumulator(scenario);
  for (const RecordedMessage& m : messages) accumulator.add(m);
  return accumulator.finish();
}

}  // namespace vine::nodes
