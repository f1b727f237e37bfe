#include "vine/nodes/lcm_frame_source.hpp"

#include <algorithm>
#include <utility>

#include "vine/visp/colour_key.hpp"

namespace vine::nodes {

void toGreyImage(const vine_lcm::camera_image_t& frame, vpImage<unsigned char>& out) {
  out.resize(static_cast<unsigned>(frame.height), static_cast<unsigned>(frame.width));
  const std::size_t n = static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height);
  if (frame.channels == 1) {
    std::copy(frame.data.begin(), frame.data.begin() + static_cast<std::ptrdiff_t>(n), out.bitmap);
    return;
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint8_t* p = &frame.data[3 * k];
    out.bitmap[k] = static_cast<unsigned char>(visp::greyOfBgr(p[0], p[1], p[2]));
  }
}

LcmFrameSource::LcmFrameSource(bus::MessageBus& bus)
    : frames_(bus, bus::channels::kCamera, [this](const vine_lcm::camera_image_t& f) {
        pending_ = f;
        has_pending_ = true;
      }) {}

bool LcmFrameSource::next(std::int64_t, vpImage<unsigned char>& grey, std::int64_t& frame_utime_us) {
  if (!has_pending_) return false;
  has_pending_ = false;
  std::swap(current_, pending_);  // no copy; pending_ keeps a buffer for the next frame
  toGreyImage(current_, grey);
  frame_utime_us = current_.utime;
  colour_ = current_.channels == 3 ? cv::Mat(current_.height, current_.width, CV_8UC3, current_.data.data()) : cv::Mat();
  return true;
}

std::unique_ptr<visp::FrameSource> openFrameSource(const visp::SourceSpec& spec, bus::MessageBus& bus,
                                                   const visp::FileSourceOptions& options) {
  if (spec.kind == visp::SourceSpec::Kind::kLcm) return std::make_unique<LcmFrameSource>(bus);
  return visp::openCaptureSource(spec, options);
}

}  // namespace vine::nodes
