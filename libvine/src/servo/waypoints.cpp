#include "vine/servo/waypoints.hpp"

#include <cmath>

#include "vine/config_error.hpp"

namespace vine::servo {

void WaypointOptions::validate() const {
  if (!std::isfinite(aligned_threshold_rad) || aligned_threshold_rad <= 0.0) {
    throw ConfigError("waypoints.aligned_threshold_deg", "must be finite and > 0");
  }
  if (!std::isfinite(aligned_dwell_s) || aligned_dwell_s < 0.0) {
    throw ConfigError("waypoints.aligned_dwell_s", "must be finite and >= 0");
  }
}

bool WaypointQueue::push(const Waypoint& waypoint) {
  if (count_ == kCapacity) return false;
  items_[count_++] = waypoint;
  return true;
}

void WaypointQueue::clear() {
  count_ = 0;
  index_ = 0;
}

const Waypoint* WaypointQueue::current() const {
  return index_ < count_ ? &items_[index_] : nullptr;
}

bool WaypointQueue::advance() {
  if (index_ + 1 >= count_) return false;
  ++index_;
  return true;
}

bool AlignmentDetector::update(std::int64_t now_us, double angular_error_rad) {
  if (!(angular_error_rad < options_.aligned_threshold_rad)) {
    below_since_valid_ = false;
    return false;
  }
  if (!below_since_valid_) {
    below_since_valid_ = true;
    below_since_us_ = now_us;
  }
  return 1e-6 * static_cast<double>(now_us - below_since_us_) >= options_.aligned_dwell_s;
}

}  // namespace vine::servo
