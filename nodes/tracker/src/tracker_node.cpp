#include "vine/nodes/tracker_node.hpp"

#include <visp3/core/vpPixelMeterConversion.h>

#include <algorithm>
#include <cmath>

#include "vine/demand.hpp"

namespace vine::nodes {

using visp::Designation;
using visp::FeatureTrackerOptions;
using visp::makeFeatureTracker;
using visp::TrackedPoint;
using visp::TrackerKind;

namespace {

FeatureTrackerOptions withKind(FeatureTrackerOptions options, TrackerKind kind) {
  options.kind = kind;
  return options;
}

}  // namespace

TrackerNode::TrackerNode(const TrackerNodeOptions& options, const vpCameraParameters& camera, bus::MessageBus& bus)
    : TrackerNode(options, camera, bus, std::make_unique<LcmFrameSource>(bus)) {}

TrackerNode::TrackerNode(const TrackerNodeOptions& options, const vpCameraParameters& camera, bus::MessageBus& bus,
                         std::unique_ptr<visp::FrameSource> source)
    : options_(options),
      camera_(camera),
      bus_(bus),
      tracker_(makeFeatureTracker(withKind(options.tracker, kindFor(options.target_id)))),
      source_(std::move(source)),
      lcm_source_(dynamic_cast<const LcmFrameSource*>(source_.get())),
      target_id_(options.target_id),
      designations_(bus, bus::channels::kDesignation, [this](const vine_lcm::designation_t& d) { onDesignation(d); }) {
  options_.colour.validate();
  if (!options_.colour_key && usesColourTracker()) {
    throw InvalidInput("tracker: 'colour' follows the colour key's mask, and colour_key is off");
  }
  if (options_.designation) designateTracker(*options_.designation);
}

bool TrackerNode::usesColourTracker() const {
  if (options_.tracker.kind == TrackerKind::kColour) return true;
  return std::any_of(options_.kind_per_target.begin(), options_.kind_per_target.end(),
                     [](const auto& entry) { return entry.second == TrackerKind::kColour; });
}

void TrackerNode::designateTracker(const Designation& designation) {
  tracker_->designate(designation);
  key_.reset();
  key_designation_ = designation;
}

TrackerKind TrackerNode::kindFor(int target_id) const {
  const auto it = options_.kind_per_target.find(target_id);
  return it == options_.kind_per_target.end() ? options_.tracker.kind : it->second;
}

void TrackerNode::designate(const Designation& designation, int target_id) {
  target_id_ = target_id;
  const TrackerKind kind = kindFor(target_id);
  if (kind != tracker_->kind()) tracker_ = makeFeatureTracker(withKind(options_.tracker, kind));
  designateTracker(designation);
}

void TrackerNode::onDesignation(const vine_lcm::designation_t& d) {
  if (d.sequence == last_designation_sequence_) return;  // the publisher's latched repeat
  last_designation_sequence_ = d.sequence;
  if (d.kind == vine_lcm::designation_t::KIND_PIXEL) {
    designate(Designation{Eigen::Vector2d(d.pixel_uv[0], d.pixel_uv[1]), options_.tracker.default_box_px}, d.target_id);
  } else {
    // The object this tracker follows: relabel the track, or (another kind of target) start
    // the right tracker, which acquires without a pixel (a dot: the largest bright region).
    // Another target's colour is not known without a pixel: no key (vine evaluate 0156: the
    // red marker just reached, relabelled as the green one next, kept its red key and held
    // the track on red for 122 frames).
    if (d.target_id != target_id_) {
      key_.reset();
      key_designation_.reset();
    }
    target_id_ = d.target_id;
    const TrackerKind kind = kindFor(d.target_id);
    if (kind != tracker_->kind()) tracker_ = makeFeatureTracker(withKind(options_.tracker, kind));
  }
}

bool TrackerNode::step(std::int64_t now_us) {
  std::int64_t frame_utime = 0;
  if (!source_->next(now_us, grey_, frame_utime)) return false;
  processFrame(trackedImage(), frame_utime, now_us);
  return true;
}

// Lights (dot) on the plain grey: a light's glare is colourless, and a click on it beside a
// coloured wall would key the wall.
const vpImage<unsigned char>& TrackerNode::trackedImage() {
  const cv::Mat* colour = source_->colourFrame();
  const TrackerKind kind = tracker_->kind();
  if (kind == TrackerKind::kDot) return grey_;
  if (options_.colour_key && colour != nullptr && key_designation_) {
    key_ = visp::sampleColourKey(*colour, key_designation_->uv_px, options_.colour);
    key_designation_.reset();
  }
  if (kind == TrackerKind::kColour) {
    if (key_ && !visp::separatesFromColourless(*key_, options_.colour)) key_.reset();  // a washed-out sample
    if (!key_ || colour == nullptr || !options_.colour_key) return noColour();
    visp::keyedMask(*colour, *key_, options_.colour, averaged_bgr_, keyed_);
    return keyed_;
  }
  if (!options_.colour_key || colour == nullptr || !key_) return grey_;
  visp::keyedGrey(*colour, *key_, options_.colour, keyed_);
  return keyed_;
}

// The colour tracker without a key sees nothing: a black frame of the grey frame's size.
const vpImage<unsigned char>& TrackerNode::noColour() {
  keyed_.resize(grey_.getHeight(), grey_.getWidth(), 0);
  return keyed_;
}

const vine_lcm::image_feature_t& TrackerNode::processFrame(const vpImage<unsigned char>& image,
                                                           std::int64_t frame_utime_us, std::int64_t now_us) {
  vine_lcm::image_feature_t& f = feature_;
  f = vine_lcm::image_feature_t{};
  f.utime = now_us;
  f.frame_utime = frame_utime_us;
  f.sequence = ++sequence_;
  f.target_id = target_id_;
  if (const std::optional<TrackedPoint> p = tracker_->track(image)) setFeaturePoint(camera_, *p, f);
  bus::publish(bus_, bus::channels::kFeature, f);
  return f;
}

void setFeaturePoint(const vpCameraParameters& camera, const TrackedPoint& p, vine_lcm::image_feature_t& f) {
  double x = 0.0, y = 0.0;
  vpPixelMeterConversion::convertPoint(camera, p.uv_px[0], p.uv_px[1], x, y);  // undistorted (Eq. 38's s)
  f.valid = std::isfinite(x) && std::isfinite(y);
  f.quality = f.valid ? p.quality : 0.0;
  f.pixel_uv[0] = p.uv_px[0];
  f.pixel_uv[1] = p.uv_px[1];
  f.normalised_xy[0] = f.valid ? x : 0.0;
  f.normalised_xy[1] = f.valid ? y : 0.0;
}

}  // namespace vine::nodes
