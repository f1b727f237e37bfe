#include "vine/launcher/real_time_watch.hpp"

#include <algorithm>
#include <iostream>

#include "vine/app/process_loop.hpp"

namespace vine::launcher {

RealTimeWatch::RealTimeWatch(bus::MessageBus& bus, std::string reporter, std::ostream& warnings)
    : reporter_(std::move(reporter)),
      warnings_(warnings),
      health_(bus, bus::channels::kHealth, [this](const vine_lcm::process_health_t& m) { onHealth(m); }) {}

bool RealTimeWatch::anyBehind() const {
  return std::any_of(records_.begin(), records_.end(), [](const auto& r) { return r.second.windows_behind > 0; });
}

void RealTimeWatch::onHealth(const vine_lcm::process_health_t& m) {
  RealTimeRecord& r = records_[m.process];
  ++r.windows;
  r.overruns_total = m.overruns_total;
  r.min_real_time_factor = std::min(r.min_real_time_factor, m.real_time_factor);
  if (m.real_time_factor >= app::kBehindRealTimeFactor) return;
  ++r.windows_behind;
  const auto now = std::chrono::steady_clock::now();
  const auto last = last_warning_.find(m.process);
  if (last != last_warning_.end() && now - last->second < std::chrono::seconds(10)) return;
  last_warning_[m.process] = now;
  warnings_ << reporter_ << ": warning: " << m.process << " is behind real time: real-time factor "
            << m.real_time_factor << " (" << m.step_rate_hz << " of " << m.nominal_rate_hz << " steps/s), "
            << m.overruns << " overruns in the last window, lateness max " << m.lateness_max_us << " us" << std::endl;
}

nlohmann::json realTimeJson(const RealTimeWatch& watch) {
  nlohmann::json processes = nlohmann::json::object();
  for (const auto& [name, r] : watch.perProcess()) {
    processes[name] = {{"health_windows", r.windows}, {"windows_behind", r.windows_behind},
                       {"min_real_time_factor", r.min_real_time_factor}, {"overruns", r.overruns_total}};
  }
  return {{"behind", watch.anyBehind()}, {"threshold", app::kBehindRealTimeFactor}, {"processes", processes}};
}

}  // namespace vine::launcher
