#pragma once
// The bus's frame source (`--source lcm`, the default): the newest VINE_CAMERA frame
// (camera_image_t, grey or BGR) with its own utime; malformed frames counted and dropped.
// The file and device sources (v4l2:, video:, images:) are the ViSP adapter library's
// (vine/visp/frame_source.hpp); openFrameSource opens any of them.
#include <visp3/core/vpImage.h>

#include <cstdint>
#include <memory>
#include <string>

#include "vine/bus/typed_channel.hpp"
#include "vine/visp/frame_source.hpp"

namespace vine::nodes {

/// Newest VINE_CAMERA frame since the last next().
class LcmFrameSource final : public visp::FrameSource {
 public:
  explicit LcmFrameSource(bus::MessageBus& bus);
  bool next(std::int64_t now_us, vpImage<unsigned char>& grey, std::int64_t& frame_utime_us) override;
  std::string describe() const override { return "lcm (VINE_CAMERA)"; }
  bool framePending() const override { return has_pending_; }
  const cv::Mat* colourFrame() const override { return colour_.empty() ? nullptr : &colour_; }
  /// Decoded but malformed or invalid frames.
  bus::ChannelCounters counters() const { return frames_.counters(); }

 private:
  vine_lcm::camera_image_t pending_;  // reused: assignment keeps the data's capacity
  vine_lcm::camera_image_t current_;  // the frame of the last next()
  cv::Mat colour_;                    // current_ as BGR (a header on its data), or empty if grey
  bool has_pending_ = false;
  bus::Subscription<vine_lcm::camera_image_t> frames_;
};

/// Opens the source: LcmFrameSource on `bus` for lcm, else visp::openCaptureSource (files
/// and devices checked now: vine::InvalidInput naming the source if missing or unreadable).
std::unique_ptr<visp::FrameSource> openFrameSource(const visp::SourceSpec& spec, bus::MessageBus& bus,
                                                   const visp::FileSourceOptions& options = {});

/// camera_image_t (grey or BGR) into a grey ViSP image (reusing `out`'s storage).
void toGreyImage(const vine_lcm::camera_image_t& frame, vpImage<unsigned char>& out);

}  // namespace vine::nodes
