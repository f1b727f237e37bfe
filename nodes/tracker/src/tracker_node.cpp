#include "vine/nodes/tracker_node.hpp"

#include <visp3/core/vpPixelMeterConversion.h>

#include <cmath>

namespace vine::nodes {

TrackerNode::TrackerNode(const TrackerNodeOptions& options, const vpCameraParameters& camera, bus::MessageBus& bus)
    : TrackerNode(options, camera, bus, std::make_unique<LcmFrameSource>(bus)) {}

TrackerNode::TrackerNode(const TrackerNodeOptions& options, const vpCameraParameters& camera, bus::MessageBus& bus,
                         std::unique_ptr<FrameSource> source)
    : options_(options),
      camera_(camera),
      bus_(bus),
      tracker_(makeFeatureTracker(options.tracker)),
      source_(std::move(source)),
      target_id_(options.target_id),
      designations_(bus, bus::channels::kDesignation, [this](const vine_lcm::designation_t& d) { onDesignation(d); }) {
  if (options_.designation) tracker_->designate(*options_.designation);
}

void TrackerNode::designate(const Designation& designation, int target_id) {
  target_id_ = target_id;
  tracker_->designate(designation);
}

void TrackerNode::onDesignation(const vine_lcm::designation_t& d) {
  if (d.sequence == last_designation_sequence_) return;  // the publisher's latched repeat
  last_designation_sequence_ = d.sequence;
  if (d.kind == vine_lcm::designation_t::KIND_PIXEL) {
    designate(Designation{Eigen::Vector2d(d.pixel_uv[0], d.pixel_uv[1]), options_.tracker.default_box_px}, d.target_id);
  } else {
    target_id_ = d.target_id;  // the object this tracker follows: relabel the track
  }
}

bool TrackerNode::step(std::int64_t now_us) {
  std::int64_t frame_utime = 0;
  if (!source_->next(now_us, grey_, frame_utime)) return false;
  processFrame(grey_, frame_utime, now_us);
  return true;
}

const vine_lcm::image_feature_t& TrackerNode::processFrame(const vpImage<unsigned char>& image,
                                                           std::int64_t frame_utime_us, std::int64_t now_us) {
  vine_lcm::image_feature_t& f = feature_;
  f = vine_lcm::image_feature_t{};
  f.utime = now_us;
  f.frame_utime = frame_utime_us;
  f.sequence = ++sequence_;
  f.target_id = target_id_;
  if (const std::optional<TrackedPoint> p = tracker_->track(image)) {
    double x = 0.0, y = 0.0;
    vpPixelMeterConversion::convertPoint(camera_, p->uv_px[0], p->uv_px[1], x, y);  // undistorted (Eq. 38's s)
    f.valid = std::isfinite(x) && std::isfinite(y);
    f.quality = f.valid ? p->quality : 0.0;
    f.pixel_uv[0] = p->uv_px[0];
    f.pixel_uv[1] = p->uv_px[1];
    f.normalised_xy[0] = f.valid ? x : 0.0;
    f.normalised_xy[1] = f.valid ? y : 0.0;
  }
  bus::publish(bus_, bus::channels::kFeature, f);
  return f;
}

}  // namespace vine::nodes
