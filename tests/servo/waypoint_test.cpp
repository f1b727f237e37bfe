// The waypoint queue (fixed capacity) and the aligned rule (threshold and dwell), and gains
// (the conservative halving and the length-aware schedule of Sec. IV-D).
#include <gtest/gtest.h>

#include "vine/demand.hpp"
#include "vine/servo/gains.hpp"
#include "vine/servo/waypoints.hpp"

namespace vine::servo {
namespace {

TEST(Waypoints, QueueAdvancesAndStaysOnTheLast) {
  WaypointQueue queue;
  EXPECT_EQ(queue.current(), nullptr);
  EXPECT_FALSE(queue.advance());
  for (int id = 0; id < WaypointQueue::kCapacity; ++id) {
    EXPECT_TRUE(queue.push({id, DesignationKind::kObject, {}}));
  }
  EXPECT_FALSE(queue.push({99, DesignationKind::kObject, {}}));
  EXPECT_EQ(queue.current()->target_id, 0);
  for (int k = 1; k < WaypointQueue::kCapacity; ++k) EXPECT_TRUE(queue.advance());
  EXPECT_FALSE(queue.advance());
  EXPECT_EQ(queue.current()->target_id, WaypointQueue::kCapacity - 1);
  queue.clear();
  EXPECT_EQ(queue.size(), 0);
  EXPECT_EQ(queue.current(), nullptr);
}

TEST(Waypoints, AlignedAfterTheDwellBelowTheThreshold) {
  WaypointOptions options;
  options.aligned_threshold_rad = 0.01;
  options.aligned_dwell_s = 0.5;
  AlignmentDetector detector(options);
  EXPECT_FALSE(detector.update(0, 0.005));
  EXPECT_FALSE(detector.update(400000, 0.005));
  EXPECT_FALSE(detector.update(450000, 0.02));  // a spike restarts the dwell
  EXPECT_FALSE(detector.update(500000, 0.005));
  EXPECT_FALSE(detector.update(900000, 0.005));
  EXPECT_TRUE(detector.update(1000000, 0.005));
  detector.reset();
  EXPECT_FALSE(detector.update(1100000, 0.005));
  options.aligned_threshold_rad = 0.0;
  EXPECT_THROW(options.validate(), InvalidInput);
}

TEST(Gains, ConservativeHalvingAndLengthSchedule) {
  GainOptions options;
  options.kp_tuned_per_s = 8.0;
  options.kd_tuned = 2.0;
  const Gains half = conservativeGains(options);
  EXPECT_DOUBLE_EQ(half.kp_per_s, 4.0);
  EXPECT_DOUBLE_EQ(half.kd, 1.0);
  // Calibrated at alpha 0.5: at alpha 1 the plant's J_s is twice J_hat, so gains halve again.
  const Gains at_full = scheduledGains(options, 0.5, 1.0);
  EXPECT_DOUBLE_EQ(at_full.kp_per_s, 2.0);
  EXPECT_DOUBLE_EQ(at_full.kd, 0.5);
  EXPECT_DOUBLE_EQ(lengthGainScale(options, 0.5, std::nullopt), 1.0);  // alpha unknown
  EXPECT_DOUBLE_EQ(lengthGainScale(options, 1.0, 0.05), options.max_length_scale);  // clamped
  options.length_aware = false;
  EXPECT_DOUBLE_EQ(lengthGainScale(options, 0.5, 1.0), 1.0);
  options.kd_tuned = -0.1;
  EXPECT_THROW(options.validate(), InvalidInput);
}

}  // namespace
}  // namespace vine::servo
