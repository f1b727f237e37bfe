#pragma once
// The eye-in-hand servo application's pieces, shared by vine-servo and its tests: the servo
// with its own camera and tracker in one process (frames from a FrameSource, features fed
// straight to the servo and also published on VINE_FEATURE), the operator's keys, and the
// display overlay (image, feature, s*, errors, pressures).
#include <optional>
#include <string>

#include "vine/visp/camera_display.hpp"
#include "vine/nodes/servo_node.hpp"
#include "vine/nodes/tracker_node.hpp"

namespace vine::nodes {

/// One step: the tracker's newest due frame (if any) into the servo, then the servo's step.
/// True when a frame was tracked.
bool stepWithOwnTracker(TrackerNode& tracker, ServoNode& servo, std::int64_t now_us);

struct OperatorKeyOptions {
  double nudge_px = 10.0;                // w/a/s/d move s* this far (servoing)
  double manual_rate_per_s = 0.3;        // w/a/s/d heading rate in manual [normalised 1/s]
};

/// Applies a key to the servo (see camera_display.hpp for the keys); false for quit.
bool applyOperatorKey(visp::OperatorKey key, ServoNode& servo, std::int64_t now_us, const OperatorKeyOptions& options = {});

/// What the display shows: the feature, s*, the state, errors and the pressures (commanded,
/// and measured when VINE_PRESSURE_STATE has been received).
visp::DisplayOverlay servoOverlay(const ServoNode& servo, const vine_lcm::image_feature_t* feature);

}  // namespace vine::nodes
