#pragma once
// "Publish at R Hz" inside a loop stepped at a higher, jittery rate: due times advance by
// exactly one period (not from the late tick), so the average rate is R; after a stall longer
// than a period the schedule restarts from now instead of bursting to catch up.
#include <cstdint>

namespace vine::nodes {

class RateSchedule {
 public:
  explicit RateSchedule(double rate_hz) : period_us_(static_cast<std::int64_t>(1e6 / rate_hz)) {}
  bool due(std::int64_t now_us) {
    if (next_due_us_ >= 0 && now_us < next_due_us_) return false;
    next_due_us_ = (next_due_us_ < 0 || now_us - next_due_us_ > period_us_) ? now_us + period_us_
                                                                            : next_due_us_ + period_us_;
    return true;
  }

 private:
  std::int64_t period_us_;
  std::int64_t next_due_us_ = -1;
};

}  // namespace vine::nodes
