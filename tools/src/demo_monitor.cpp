#include "vine/tools/demo_monitor.hpp"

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
  bus_.subscribeRaw(".*", [this](const std::string& channel, const std::uint8_t*, std::size_t) {  // LCM's regex
    if (channel.rfind("LCM_", 0) != 0) ++counts_[channel];  // not LCM's own (self test)
  });
  bus_.subscribeRaw(bus::channels::kSimTruth, [this](const std::string&, const std::uint8_t*, std::size_t) {
    onSimTruth();
  });
  bus_.subscribeRaw(bus::channels::kJacobianCalibration,
                    [this](const std::string&, const std::uint8_t* data, std::size_t size) {
                      if (!accepted_) onCalibrationResult(data, size);
                    });
  bus_.subscribeRaw(bus::channels::kServoStatus, [this](const std::string&, const std::uint8_t* data, std::size_t size) {
    if (refused_utime_ >= 0) onServoStatus(data, size);
  });
}

double DemoMonitor::elapsedS() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

void DemoMonitor::onSimTruth() {
  if (calibration_started_) return;
  calibration_started_ = Clock::now();
  std::cerr << "vine demo: simulator running after " << elapsedS() << " s; servo calibrating" << std::endl;
}

// The scenario runs from the accepted calibration, or from the last refusal.
void DemoMonitor::onCalibrationResult(const std::uint8_t* data, std::size_t size) {
  bus::ChannelCounters ignored;
  const auto m = bus::decodeChecked<vine_lcm::jacobian_calibration_t>(data, size, ignored);
  if (!m) return;
  calibrated_ = Clock::now();
  accepted_ = m->ok;
  refused_utime_ = m->ok ? -1 : m->utime;
  std::cerr << "vine demo: calibration " << m->status << " after " << elapsedS() << " s; running the scenario ("
            << std::chrono::duration<double>(duration_).count() << " s" << (m->ok ? "" : " unless it is tried again")
            << ")" << std::endl;
}

// A status newer than the refusal that says "calibrating": the servo tries again (at once),
// and the run waits for that attempt's result as it waited for the first.
void DemoMonitor::onServoStatus(const std::uint8_t* data, std::size_t size) {
  bus::ChannelCounters ignored;
  const auto m = bus::decodeChecked<vine_lcm::servo_status_t>(data, size, ignored);
  if (!m || m->utime <= refused_utime_ || m->state != vine_lcm::servo_status_t::STATE_CALIBRATING) return;
  refused_utime_ = -1;
  calibrated_.reset();
  calibration_started_ = Clock::now();
  std::cerr << "vine demo: the servo calibrates again after " << elapsedS() << " s" << std::endl;
}

bool DemoMonitor::finished(Clock::time_point now) const {
  if (calibrated_) return now >= *calibrated_ + duration_;
  if (calibration_started_) return now >= *calibration_started_ + max_calibration_;
  return now >= started_ + seconds(kStartTimeout_s);
}

bool DemoMonitor::poll() {
  bus_.dispatchMicros(20'000);
  return !finished(Clock::now());
}

}  // namespace vine::tools
