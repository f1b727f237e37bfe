#pragma once
// A queue of targets (Figs. 1, 18, 20: grow to one object, then the next). Each waypoint is
// a designation (a pixel in the tip camera, or an object the tracker already follows) with
// the target id that the tracker stamps on its features; the servo follows only features
// with the current waypoint's id. The queue advances on an operator command, or when the
// target has been aligned (angular error below a threshold) for a dwell time. The servo
// never commands growth: reaching a target is the operator's (or scenario's) growth.
#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace vine::servo {

/// Numbering as in vine_lcm::designation_t.kind.
enum class DesignationKind : std::uint8_t { kPixel = 0, kObject = 1 };

struct Waypoint {
  int target_id = 0;
  DesignationKind kind = DesignationKind::kObject;
  Eigen::Vector2d pixel_uv = Eigen::Vector2d::Zero();  // for kPixel [px]
};

struct WaypointOptions {
  double aligned_threshold_rad = 0.017453292519943295;  // 1 deg
  double aligned_dwell_s = 1.0;
  bool advance_when_aligned = true;

  /// Throws vine::InvalidInput naming the field ("waypoints.aligned_threshold_deg").
  void validate() const;
};

/// Fixed capacity (vine_lcm::waypoint_list_t::MAX_COUNT), no allocation.
class WaypointQueue {
 public:
  static constexpr int kCapacity = 32;

  /// False (and nothing added) when full.
  bool push(const Waypoint& waypoint);
  void clear();
  int size() const { return count_; }
  int index() const { return index_; }  // the current waypoint, or size() when exhausted
  /// nullptr when empty or exhausted.
  const Waypoint* current() const;
  /// Moves to the next waypoint; false if there is none (the queue then stays on the last).
  bool advance();

 private:
  std::array<Waypoint, kCapacity> items_{};
  int count_ = 0;
  int index_ = 0;
};

/// The aligned rule: error below the threshold continuously for the dwell time.
class AlignmentDetector {
 public:
  explicit AlignmentDetector(const WaypointOptions& options = {}) : options_(options) {}
  /// True once the error has stayed below the threshold for aligned_dwell_s.
  bool update(std::int64_t now_us, double angular_error_rad);
  void reset() { below_since_valid_ = false; }

 private:
  WaypointOptions options_;
  bool below_since_valid_ = false;
  std::int64_t below_since_us_ = 0;
};

}  // namespace vine::servo
