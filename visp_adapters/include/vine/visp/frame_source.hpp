#pragma once
// Where camera frames come from, behind one interface, chosen by a source string:
//
//   lcm                      VINE_CAMERA (camera_image_t, grey or BGR): the bus's source,
//                            vine/nodes/lcm_frame_source.hpp (the tracker node's library)
//   v4l2:/dev/video0         a V4L2 camera (V4l2Camera: input, pixel format, size and rate
//                            set and read back; utime = the driver's capture time)
//   video:FILE               a video file (vpVideoReader, OpenCV underneath)
//   images:PATTERN           an image sequence, printf pattern (vpVideoReader), e.g.
//                            images:frames/f_%04d.png
//
// Frames from files carry utimes from their frame rate: frame k has
// start + round(k * 1e6 / fps) us, where start is `start_utime_us` or else the `now` of the
// first next() call; they are delivered when `now` reaches their utime (real-time playback
// in a process, lockstep in tests). fps is the video's own rate unless `fps` is given; an
// image sequence needs `fps` (default 30). Every frame is grey, written into the caller's
// image (its storage reused: no allocation per frame once sized). A source whose frames are
// not the camera file's size (expected_width/height) is refused when it is opened.
#include <visp3/core/vpImage.h>

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>

#include "vine/visp/v4l2_camera.hpp"

namespace vine::visp {

struct SourceSpec {
  enum class Kind { kLcm, kV4l2, kVideo, kImages };
  Kind kind = Kind::kLcm;
  std::string path;  // device, file or pattern
};

/// Parses a source string; vine::InvalidInput naming it (and the accepted forms) otherwise.
SourceSpec parseSourceSpec(const std::string& text);

struct FrameSourceOptions {
  double fps = 0.0;                // files: 0 = the video's own rate (images: 30)
  std::int64_t start_utime_us = 0;  // files: 0 = the now of the first next()
  // The camera file's image_width/image_height: frames of another size are refused (0: any).
  unsigned expected_width = 0, expected_height = 0;
  V4l2Options v4l2;                // v4l2: sources; width/height replaced by expected_* if set
};
using FileSourceOptions = FrameSourceOptions;

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame due at `now_us` into `grey`; false if none is (yet) available.
  virtual bool next(std::int64_t now_us, vpImage<unsigned char>& grey, std::int64_t& frame_utime_us) = 0;
  /// A file source after its last frame; live sources never finish.
  virtual bool finished() const { return false; }
  /// A pushed frame (LCM) is waiting for next(): an event-driven process steps at once.
  /// Pulled sources (files, cameras) return false and are polled at the process's rate.
  virtual bool framePending() const { return false; }
  virtual std::string describe() const = 0;
  /// The last next()'s frame in colour (8-bit BGR), valid until the next call, for sources
  /// that have it (the bus's BGR frames); nullptr otherwise.
  virtual const cv::Mat* colourFrame() const { return nullptr; }
};

/// Opens a file or device source (checked now: vine::InvalidInput naming the source if
/// missing or unreadable). The lcm kind is the bus's: vine::nodes::openFrameSource opens it.
std::unique_ptr<FrameSource> openCaptureSource(const SourceSpec& spec, const FileSourceOptions& options = {});

}  // namespace vine::visp
