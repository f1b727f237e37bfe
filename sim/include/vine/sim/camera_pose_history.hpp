#pragma once
// The camera's recent poses, so that a frame can be rendered as exposed over time (motion
// blur, rolling shutter: camera_effects.hpp). A fixed-capacity ring of timestamped poses,
// allocated once: recording and querying allocate nothing.
//
// The simulator records the camera pose of every physics tick (its state as it stands after
// the tick: the tip of the latest shape solve, 200 Hz, and the spin of the tick), and a frame
// queries times within its exposure. Between two records the pose is interpolated: position
// linearly, rotation by slerp; before the oldest record and after the newest the pose is
// held. A query at a recorded time returns that record exactly (bit for bit), so a frame
// whose every sample falls on the newest record equals the ideal render of that pose.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace vine::sim {

struct CameraPose {
  Eigen::Matrix3d R_BaseCamera = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_BaseCamera_Base = Eigen::Vector3d::Zero();
};

class CameraPoseHistory {
 public:
  /// Keeps the newest `capacity` records (at least 2).
  explicit CameraPoseHistory(std::size_t capacity);

  /// Appends the pose at `utime`, which must be at or after the newest record's (at the same
  /// time it replaces that record).
  void record(std::int64_t utime, const Eigen::Matrix3d& R_BaseCamera, const Eigen::Vector3d& p_BaseCamera_Base);
  /// The pose at time t_us (microseconds, fractional): interpolated, or held beyond the
  /// records. At least one record must exist.
  CameraPose at(double t_us) const;

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return records_.size(); }
  std::int64_t oldestUs() const;
  std::int64_t newestUs() const;

 private:
  struct Record {
    std::int64_t utime = 0;
    Eigen::Matrix3d R_BaseCamera = Eigen::Matrix3d::Identity();
    Eigen::Quaterniond q_BaseCamera = Eigen::Quaterniond::Identity();
    Eigen::Vector3d p_BaseCamera_Base = Eigen::Vector3d::Zero();
  };
  const Record& fromOldest(std::size_t i) const { return records_[(first_ + i) % records_.size()]; }

  std::vector<Record> records_;
  std::size_t first_ = 0;  // the oldest record's slot
  std::size_t size_ = 0;
};

}  // namespace vine::sim
