#pragma once
// The tracker process: camera frames in (VINE_CAMERA), the tracked target out (VINE_FEATURE)
// in undistorted normalised and pixel coordinates, stamped with the frame's utime. Loss is
// reported (valid = false) and the target re-acquired on a later frame.
#include <visp3/core/vpCameraParameters.h>

#include <optional>

#include "vine/bus/typed_channel.hpp"
#include "vine/nodes/blob_tracker.hpp"

namespace vine::nodes {

struct TrackerNodeOptions {
  BlobTrackerOptions blob;
  int target_id = 0;
};

class TrackerNode {
 public:
  TrackerNode(const TrackerNodeOptions& options, const vpCameraParameters& camera, bus::MessageBus& bus);
  /// Tracks the newest frame received since the last step (older ones are skipped).
  void step(std::int64_t now_us);
  /// Tracks one frame directly (video-file and image-sequence sources).
  void processFrame(const vpImage<unsigned char>& image, std::int64_t frame_utime_us, std::int64_t now_us);
  /// A frame arrived since the last step (the process steps at once: event-driven).
  bool framePending() const { return pending_frame_utime_.has_value(); }
  const bus::ChannelCounters& cameraCounters() const { return frames_.counters(); }
  std::int64_t published() const { return sequence_; }
  const BlobTracker& tracker() const { return tracker_; }

 private:
  TrackerNodeOptions options_;
  vpCameraParameters camera_;
  bus::MessageBus& bus_;
  BlobTracker tracker_;
  std::optional<std::int64_t> pending_frame_utime_;  // the newest frame, already in grey_
  vpImage<unsigned char> grey_;
  std::int64_t sequence_ = 0;
  bus::Subscription<vine_lcm::camera_image_t> frames_;
};

/// camera_image_t (grey or BGR) into a grey ViSP image (reusing `out`'s storage).
void toGreyImage(const vine_lcm::camera_image_t& frame, vpImage<unsigned char>& out);

}  // namespace vine::nodes
