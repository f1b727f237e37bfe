#include "vine/sim/camera_pose_history.hpp"

#include <algorithm>

#include "vine/demand.hpp"

namespace vine::sim {

CameraPoseHistory::CameraPoseHistory(std::size_t capacity) : records_(std::max<std::size_t>(capacity, 2)) {}

void CameraPoseHistory::record(std::int64_t utime, const Eigen::Matrix3d& R_BaseCamera,
                               const Eigen::Vector3d& p_BaseCamera_Base) {
  VINE_DEMAND(size_ == 0 || utime >= newestUs());
  if (size_ > 0 && utime == newestUs()) {
    --size_;  // overwritten below
  } else if (size_ == records_.size()) {
    first_ = (first_ + 1) % records_.size();
    --size_;
  }
  Record& r = records_[(first_ + size_) % records_.size()];
  ++size_;
  r.utime = utime;
  r.R_BaseCamera = R_BaseCamera;
  r.q_BaseCamera = Eigen::Quaterniond(R_BaseCamera).normalized();
  r.p_BaseCamera_Base = p_BaseCamera_Base;
}

std::int64_t CameraPoseHistory::oldestUs() const {
  VINE_DEMAND(size_ > 0);
  return fromOldest(0).utime;
}

std::int64_t CameraPoseHistory::newestUs() const {
  VINE_DEMAND(size_ > 0);
  return fromOldest(size_ - 1).utime;
}

CameraPose CameraPoseHistory::at(double t_us) const {
  VINE_DEMAND(size_ > 0);
  const Record& newest = fromOldest(size_ - 1);
  if (t_us >= static_cast<double>(newest.utime)) return {newest.R_BaseCamera, newest.p_BaseCamera_Base};
  const Record& oldest = fromOldest(0);
  if (t_us <= static_cast<double>(oldest.utime)) return {oldest.R_BaseCamera, oldest.p_BaseCamera_Base};
  // Binary search for the last record at or before t: records [0, lo] are at or before it.
  std::size_t lo = 0, hi = size_ - 1;  // time(lo) <= t < time(hi)
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    (static_cast<double>(fromOldest(mid).utime) <= t_us ? lo : hi) = mid;
  }
  const Record& a = fromOldest(lo);
  const Record& b = fromOldest(hi);
  const double w = (t_us - static_cast<double>(a.utime)) / static_cast<double>(b.utime - a.utime);
  if (w <= 0.0) return {a.R_BaseCamera, a.p_BaseCamera_Base};
  return {a.q_BaseCamera.slerp(w, b.q_BaseCamera).toRotationMatrix(),
          (1.0 - w) * a.p_BaseCamera_Base + w * b.p_BaseCamera_Base};
}

}  // namespace vine::sim
