#include "demo_monitor.hpp"

#include <iostream>

#include "vine/bus/typed_channel.hpp"

namespace vine::tools {
namespace {

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

constexpr double kStartTimeout_s = 30.0;

}  // namespace

DemoMonitor::DemoMonitor(bus::MessageBus& bus, double duration_s, double max_calibration_s)
    : bus_(bus),
      duration_(seconds(duration_s)),
      max_calibration_(seconds(max_calibration_s)),
      real_time_(bus, "vine demo", std::cerr) {
  bus_.subscribeRaw(".*", [this](const std::string& channel, const std::uint8_t* data, std::size_t size) {
    onMessage(channel, data, size);
  });
}

double DemoMonitor::elapsedS() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

void DemoMonitor::onMessage(const std::string& channel, const std::uint8_t* data, std::size_t size) {
  if (channel.rfind("LCM_", 0) == 0) return;  // LCM's own (self test)
  ++counts_[channel];
  if (channel == bus::channels::kSimTruth && !first_truth_) {
    first_truth_ = Clock::now();
    std::cerr << "vine demo: simulator running after " << elapsedS() << " s; servo calibrating" << std::endl;
  } else if (channel == bus::channels::kJacobianCalibration && !accepted_) {
    // The scenario runs from the accepted calibration, or from the last refusal: a refused
    // attempt may be tried again at once (calibration.retries_at_once), the scenario held.
    bus::ChannelCounters ignored;
    if (auto m = bus::decodeChecked<vine_lcm::jacobian_calibration_t>(data, size, ignored)) {
      calibrated_ = Clock::now();
      accepted_ = m->ok;
      std::cerr << "vine demo: calibration " << m->status << " after " << elapsedS() << " s; running the scenario ("
                << std::chrono::duration<double>(duration_).count() << " s" << (m->ok ? "" : " unless it is tried again")
                << ")" << std::endl;
    }
  }
}

bool DemoMonitor::finished(Clock::time_point now) const {
  if (calibrated_) return now >= *calibrated_ + duration_;
  if (first_truth_) return now >= *first_truth_ + max_calibration_;
  return now >= started_ + seconds(kStartTimeout_s);
}

bool DemoMonitor::poll() {
  bus_.dispatchMicros(20'000);
  return !finished(Clock::now());
}

}  // namespace vine::tools
