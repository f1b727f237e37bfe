#pragma once
// A V4L2 capture device driven directly through the kernel's API (linux/videodev2.h), because
// ViSP's vpV4l2Grabber offers only 25 or 50 fps, no MJPEG, and input 2 by default (which a
// webcam refuses): every setting is set and then read back, and a device that does not take
// it is an error naming the setting and what the driver gave instead.
//   - input (VIDIOC_S_INPUT / G_INPUT), pixel format MJPG or YUYV and size (S_FMT, read back:
//     a size other than the camera file's is refused), frame rate (S_PARM, read back: a rate
//     more than 1 % off is refused);
//   - memory-mapped buffers, dequeued without blocking (poll() with a timeout): a silent
//     camera cannot hang the tracker's loop;
//   - each frame stamped with the driver's capture time: the buffer's CLOCK_MONOTONIC time
//     stamp moved onto the system clock (utime, like every other message) by the offset
//     between the two clocks read at dequeue;
//   - grey frames: the Y bytes of YUYV, or the MJPEG frame decoded to grey by OpenCV.
#include <visp3/core/vpImage.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vine::visp {

struct V4l2Options {
  int input = 0;                      // VIDIOC_S_INPUT index (capture devices: 0 is usual)
  std::string pixel_format = "YUYV";  // YUYV or MJPG
  unsigned width = 640, height = 480; // must equal the camera file's image_width/height
  double fps = 30.0;                  // the paper's camera rate
  int buffers = 4;
  void validate() const;              // vine::InvalidInput naming the option
};

/// What the device delivers after the settings were read back.
struct V4l2Settings {
  int input = 0;
  std::string input_name;
  std::string pixel_format;
  unsigned width = 0, height = 0;
  double fps = 0.0;
  std::string driver, card;
  bool monotonic_timestamps = false;  // V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC
};

class V4l2Camera {
 public:
  /// Opens and configures `device`, starts streaming. vine::InvalidInput naming the device
  /// and the setting on any refusal.
  V4l2Camera(const std::string& device, const V4l2Options& options);
  ~V4l2Camera();
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  /// The next frame if one arrives within `timeout_ms` (0: only if ready now): grey image and
  /// capture utime [us, system clock]. false: none yet. Throws std::runtime_error if the
  /// device fails (unplugged).
  bool grab(vpImage<unsigned char>& grey, std::int64_t& capture_utime_us, int timeout_ms);
  const V4l2Settings& settings() const { return settings_; }
  /// Frames whose MJPEG data did not decode (dropped).
  std::int64_t corruptFrames() const { return corrupt_; }

 private:
  void close();
  void configure(const V4l2Options& options);
  void startStreaming(int buffers);
  bool decode(const std::uint8_t* data, std::size_t size, vpImage<unsigned char>& grey);

  std::string device_;
  int fd_ = -1;
  V4l2Settings settings_;
  std::uint32_t fourcc_ = 0;
  std::vector<std::pair<void*, std::size_t>> buffers_;
  std::int64_t corrupt_ = 0;
  bool streaming_ = false;
};

}  // namespace vine::visp
