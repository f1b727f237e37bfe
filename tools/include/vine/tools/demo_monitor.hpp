#pragma once
// The multi-process demo's supervisor on the bus: counts every channel, reports the start-up
// calibration, and ends the run the way the lockstep demo does (the scenario's duration after
// the calibration; max_calibration_s without one; 30 s without any simulator output; a refused
// calibration that the servo tries again at once, calibration.retries_at_once, is waited for
// as the simulator holds its scenario for it: SimNode::onCalibrationResult). Warns
// when a process (the simulator above all) falls behind real time (RealTimeWatch).
#include <chrono>
#include <map>
#include <optional>
#include <string>

#include "vine/launcher/real_time_watch.hpp"
#include "vine/bus/message_bus.hpp"

namespace vine::tools {

class DemoMonitor {
 public:
  DemoMonitor(bus::MessageBus& bus, double duration_s, double max_calibration_s);
  /// Dispatches the bus for up to 20 ms; false once the run is over.
  bool poll();
  const std::map<std::string, std::int64_t>& counts() const { return counts_; }
  double elapsedS() const;
  const launcher::RealTimeWatch& realTime() const { return real_time_; }
  using Clock = std::chrono::steady_clock;
  /// Whether the run is over at `now` (poll() asks at the present).
  bool finished(Clock::time_point now) const;

 private:
  void onSimTruth();
  void onCalibrationResult(const std::uint8_t* data, std::size_t size);
  void onServoStatus(const std::uint8_t* data, std::size_t size);

  bus::MessageBus& bus_;
  Clock::duration duration_, max_calibration_;
  Clock::time_point started_ = Clock::now();
  // calibration_started_: the simulator's first output, then each retry's first status;
  // calibrated_: the newest result, cleared while a retry runs.
  std::optional<Clock::time_point> calibration_started_, calibrated_;
  std::int64_t refused_utime_ = -1;  // the newest refusal's utime (servo clock); -1: none pending
  bool accepted_ = false;
  std::map<std::string, std::int64_t> counts_;
  launcher::RealTimeWatch real_time_;
};

}  // namespace vine::tools
