#pragma once
// The tracker process's node: frames from a FrameSource (default: VINE_CAMERA), one
// FeatureTracker (dot, klt or template: the ViSP adapter library's vine/visp/feature_tracker.hpp), the tracked target out on
// VINE_FEATURE in undistorted normalised and pixel coordinates, stamped with the frame's
// utime, one feature per frame. Loss is reported (valid = false) and the target
// re-acquired on a later frame. Designations: a pixel designation_t on VINE_DESIGNATION
// (or designate(), from a click or the config) moves the tracker there; an object
// designation relabels the current track with its target id. A designation repeating the
// last one's sequence (a latched repeat) changes nothing. kind_per_target picks the tracker
// by the designated target (dot for a light, template for a coloured marker): a
// designation of a target whose kind differs from the running tracker's replaces it.
// Colour key (vine/visp/colour_key.hpp): with a source that has colour (the bus's BGR
// frames), KLT and template track a keyed grey image that keeps only the designated
// pixel's colour, sampled on the first frame after each pixel designation; a colourless
// designation (or colour_key off, or a grey source) tracks the plain grey. The colour
// tracker follows the key's mask (keyedMask); without a key it sees a black frame and
// reports the target lost until a pixel designation on a coloured pixel. The dot tracker
// (lights) always tracks the plain grey.
#include <visp3/core/vpCameraParameters.h>

#include <map>
#include <memory>
#include <optional>

#include "vine/bus/typed_channel.hpp"
#include "vine/nodes/lcm_frame_source.hpp"
#include "vine/visp/colour_key.hpp"
#include "vine/visp/feature_tracker.hpp"
#include "vine/visp/frame_source.hpp"

namespace vine::nodes {

struct TrackerNodeOptions {
  visp::FeatureTrackerOptions tracker;
  int target_id = 0;
  std::optional<visp::Designation> designation;  // from the config (--designate U,V)
  /// The tracker for a target id (others: tracker.kind); the start uses target_id's.
  std::map<int, visp::TrackerKind> kind_per_target;
  bool colour_key = true;  // klt, template, colour on colour frames: track the designated colour
  visp::ColourKeyOptions colour;
};

/// The tracked pixel into a feature: pixel, undistorted normalised coordinates through the
/// camera's Kannala-Brandt model, quality; not valid if the pixel does not unproject.
void setFeaturePoint(const vpCameraParameters& camera, const visp::TrackedPoint& point, vine_lcm::image_feature_t& feature);

class TrackerNode {
 public:
  /// Frames from VINE_CAMERA on `bus`.
  TrackerNode(const TrackerNodeOptions& options, const vpCameraParameters& camera, bus::MessageBus& bus);
  /// Frames from `source` (a file or a camera); VINE_DESIGNATION still from `bus`.
  TrackerNode(const TrackerNodeOptions& options, const vpCameraParameters& camera, bus::MessageBus& bus,
              std::unique_ptr<visp::FrameSource> source);
  /// Tracks the newest frame the source has due at now (older LCM frames are skipped).
  /// True when a frame was tracked (and a feature published).
  bool step(std::int64_t now_us);
  /// Tracks one frame directly.
  const vine_lcm::image_feature_t& processFrame(const vpImage<unsigned char>& image, std::int64_t frame_utime_us,
                                                std::int64_t now_us);
  /// Track this pixel (a click) from the next frame on, as target `target_id`.
  void designate(const visp::Designation& designation, int target_id);

  /// A frame arrived that step() will track (event-driven processes step at once).
  bool framePending() const { return source_->framePending(); }
  /// Malformed or invalid VINE_CAMERA frames (zero for a file or device source).
  bus::ChannelCounters cameraCounters() const { return lcm_source_ ? lcm_source_->counters() : bus::ChannelCounters{}; }
  bus::ChannelCounters designationCounters() const { return designations_.counters(); }
  std::int64_t published() const { return sequence_; }
  const visp::FeatureTracker& tracker() const { return *tracker_; }
  const visp::FrameSource& source() const { return *source_; }
  /// The last frame tracked and its feature (for a display).
  const vpImage<unsigned char>& lastImage() const { return grey_; }
  const vine_lcm::image_feature_t& lastFeature() const { return feature_; }
  /// The colour key of the current designation, if it has one (see the file comment).
  const std::optional<visp::ColourKey>& colourKey() const { return key_; }

 private:
  void onDesignation(const vine_lcm::designation_t& d);
  visp::TrackerKind kindFor(int target_id) const;
  void designateTracker(const visp::Designation& designation);
  /// The image the tracker is given for the frame just read: the keyed grey, or grey_.
  const vpImage<unsigned char>& trackedImage();
  const vpImage<unsigned char>& noColour();
  bool usesColourTracker() const;

  TrackerNodeOptions options_;
  vpCameraParameters camera_;
  bus::MessageBus& bus_;
  std::unique_ptr<visp::FeatureTracker> tracker_;
  std::unique_ptr<visp::FrameSource> source_;
  const LcmFrameSource* lcm_source_;  // source_ when it is the bus's, else nullptr
  vpImage<unsigned char> grey_;
  vpImage<unsigned char> keyed_;
  cv::Mat averaged_bgr_;  // the colour tracker's averaged frame (keyedMask's buffer)
  std::optional<visp::Designation> key_designation_;  // designated, key not yet sampled
  std::optional<visp::ColourKey> key_;
  vine_lcm::image_feature_t feature_{};
  int target_id_ = 0;
  std::int64_t last_designation_sequence_ = -1;
  std::int64_t sequence_ = 0;
  bus::Subscription<vine_lcm::designation_t> designations_;
};

}  // namespace vine::nodes
