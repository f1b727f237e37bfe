#include "vine/nodes/tracker_node.hpp"

#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>

namespace vine::nodes {

void toGreyImage(const vine_lcm::camera_image_t& frame, vpImage<unsigned char>& out) {
  out.resize(static_cast<unsigned>(frame.height), static_cast<unsigned>(frame.width));
  const std::size_t n = static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height);
  if (frame.channels == 1) {
    std::copy(frame.data.begin(), frame.data.begin() + static_cast<std::ptrdiff_t>(n), out.bitmap);
    return;
  }
  for (std::size_t k = 0; k < n; ++k) {  // BGR -> grey (ITU-R BT.601 weights)
    const std::uint8_t* p = &frame.data[3 * k];
    out.bitmap[k] = static_cast<unsigned char>((29 * p[0] + 150 * p[1] + 77 * p[2]) >> 8);
  }
}

TrackerNode::TrackerNode(const TrackerNodeOptions& options, const vpCameraParameters& camera, bus::MessageBus& bus)
    : options_(options),
      camera_(camera),
      bus_(bus),
      tracker_(options.blob),
      frames_(bus, bus::channels::kCamera, [this](const vine_lcm::camera_image_t& f) {
        toGreyImage(f, grey_);  // straight into the image (no copy of the message)
        pending_frame_utime_ = f.utime;
      }) {}

void TrackerNode::step(std::int64_t now_us) {
  if (!pending_frame_utime_) return;
  const std::int64_t frame_utime = *pending_frame_utime_;
  pending_frame_utime_.reset();
  processFrame(grey_, frame_utime, now_us);
}

void TrackerNode::processFrame(const vpImage<unsigned char>& image, std::int64_t frame_utime_us, std::int64_t now_us) {
  vine_lcm::image_feature_t f{};
  f.utime = now_us;
  f.frame_utime = frame_utime_us;
  f.sequence = ++sequence_;
  f.target_id = options_.target_id;
  if (const std::optional<Eigen::Vector2d> uv = tracker_.track(image)) {
    double x = 0.0, y = 0.0;
    vpPixelMeterConversion::convertPoint(camera_, (*uv)[0], (*uv)[1], x, y);  // undistorted (Eq. 38's s)
    f.valid = true;
    f.quality = 1.0;
    f.pixel_uv[0] = (*uv)[0];
    f.pixel_uv[1] = (*uv)[1];
    f.normalised_xy[0] = x;
    f.normalised_xy[1] = y;
  }
  bus::publish(bus_, bus::channels::kFeature, f);
}

}  // namespace vine::nodes
