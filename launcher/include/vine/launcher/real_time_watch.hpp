#pragma once
// Knowing when real time is lost: watches VINE_HEALTH and warns (on `warnings`) when a
// process's real-time factor drops below app::kBehindRealTimeFactor (its periodic loop fell
// behind the wall clock; for vine-sim: the simulated world is stepped less often than it
// should be), and keeps per process what summary.json records: health windows seen, windows
// behind, the lowest factor and the overruns. A process behind is warned about when it first
// falls behind and then at most every 10 s.
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "vine/bus/message_bus.hpp"
#include "vine/bus/typed_channel.hpp"

namespace vine::launcher {

struct RealTimeRecord {
  std::int64_t windows = 0;          // health messages seen
  std::int64_t windows_behind = 0;   // with real_time_factor < kBehindRealTimeFactor
  double min_real_time_factor = 1.0;
  std::int64_t overruns_total = 0;   // the last report's (since the process started)
};

class RealTimeWatch {
 public:
  RealTimeWatch(bus::MessageBus& bus, std::string reporter, std::ostream& warnings);
  const std::map<std::string, RealTimeRecord>& perProcess() const { return records_; }
  bool anyBehind() const;

 private:
  void onHealth(const vine_lcm::process_health_t& m);

  std::string reporter_;
  std::ostream& warnings_;
  std::map<std::string, RealTimeRecord> records_;
  std::map<std::string, std::chrono::steady_clock::time_point> last_warning_;
  bus::Subscription<vine_lcm::process_health_t> health_;
};

/// What summary.json records of real time: {"behind", "threshold", "processes": {name:
/// {"health_windows", "windows_behind", "min_real_time_factor", "overruns"}}}.
nlohmann::json realTimeJson(const RealTimeWatch& watch);

}  // namespace vine::launcher
