#pragma once
// The multi-process demo's supervisor on the bus: counts every channel, reports the start-up
// calibration, and ends the run the way the lockstep demo does (the scenario's duration after
// the calibration; max_calibration_s without one; 30 s without any simulator output). Warns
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

 private:
  using Clock = std::chrono::steady_clock;
  void onMessage(const std::string& channel, const std::uint8_t* data, std::size_t size);
  bool finished(Clock::time_point now) const;

  bus::MessageBus& bus_;
  Clock::duration duration_, max_calibration_;
  Clock::time_point started_ = Clock::now();
  std::optional<Clock::time_point> first_truth_, calibrated_;  // calibrated_: the newest result
  bool accepted_ = false;
  std::map<std::string, std::int64_t> counts_;
  launcher::RealTimeWatch real_time_;
};

}  // namespace vine::tools
