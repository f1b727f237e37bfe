#include "vine/visp/frame_source.hpp"

#include <visp3/core/vpException.h>
#include <visp3/io/vpVideoReader.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "vine/demand.hpp"

namespace vine::visp {
namespace {

constexpr const char* kForms = "lcm, v4l2:DEVICE, video:FILE or images:PATTERN";

/// Frames of a video file or an image sequence, paced by their frame rate.
class FileFrameSource final : public FrameSource {
 public:
  FileFrameSource(const SourceSpec& spec, const FileSourceOptions& options) : name_(describeSpec(spec)) {
    if (!(options.fps >= 0.0) || !std::isfinite(options.fps)) throw InvalidInput("--fps: must be finite and >= 0");
    try {
      reader_.setFileName(spec.path);
      reader_.open(first_);
    } catch (const vpException& e) {
      throw InvalidInput("--source " + name_ + ": cannot open: " + e.getStringMessage());
    }
    if ((options.expected_width > 0 && first_.getWidth() != options.expected_width) ||
        (options.expected_height > 0 && first_.getHeight() != options.expected_height)) {
      throw InvalidInput("--source " + name_ + ": frames are " + std::to_string(first_.getWidth()) + "x" +
                         std::to_string(first_.getHeight()) + ", not the camera file's " +
                         std::to_string(options.expected_width) + "x" + std::to_string(options.expected_height) +
                         " (image_width/image_height)");
    }
    double fps = options.fps;
    if (fps == 0.0) fps = spec.kind == SourceSpec::Kind::kVideo ? reader_.getFramerate() : 30.0;
    if (!(fps > 0.0) || !std::isfinite(fps)) throw InvalidInput("--source " + name_ + ": no frame rate in the file: give --fps");
    period_us_ = 1e6 / fps;
    start_utime_us_ = options.start_utime_us;
  }

  bool next(std::int64_t now_us, vpImage<unsigned char>& grey, std::int64_t& frame_utime_us) override {
    if (finished_) return false;
    if (start_utime_us_ == 0) start_utime_us_ = now_us;
    const std::int64_t due = start_utime_us_ + std::llround(static_cast<double>(index_) * period_us_);
    if (now_us < due) return false;
    // open() read the first frame to check the file, then rewound: acquire() starts at it.
    if (reader_.end()) {
      finished_ = true;
      return false;
    }
    try {
      reader_.acquire(grey);
    } catch (const vpException&) {
      finished_ = true;
      return false;
    }
    frame_utime_us = due;
    ++index_;
    return true;
  }

  bool finished() const override { return finished_; }
  std::string describe() const override { return name_; }

 private:
  static std::string describeSpec(const SourceSpec& spec) {
    return (spec.kind == SourceSpec::Kind::kVideo ? "video:" : "images:") + spec.path;
  }
  std::string name_;
  vpVideoReader reader_;
  vpImage<unsigned char> first_;
  bool finished_ = false;
  double period_us_ = 0.0;
  std::int64_t start_utime_us_ = 0;
  std::int64_t index_ = 0;
};

/// A V4L2 camera, polled without blocking; frames carry the driver's capture time.
class V4l2FrameSource final : public FrameSource {
 public:
  V4l2FrameSource(const std::string& device, const FrameSourceOptions& options)
      : device_(device), camera_(open(device, options)) {}
  bool next(std::int64_t, vpImage<unsigned char>& grey, std::int64_t& frame_utime_us) override {
    return camera_.grab(grey, frame_utime_us, 0);
  }
  std::string describe() const override {
    const V4l2Settings& s = camera_.settings();
    char text[256];
    std::snprintf(text, sizeof text, "v4l2:%s (%ux%u %s at %.3g fps, input %d '%s', %s)", device_.c_str(), s.width, s.height,
                  s.pixel_format.c_str(), s.fps, s.input, s.input_name.c_str(), s.driver.c_str());
    return text;
  }

 private:
  static V4l2Camera open(const std::string& device, const FrameSourceOptions& options) {
    if (!std::filesystem::exists(device)) throw InvalidInput("--source v4l2:" + device + ": no such device");
    V4l2Options v4l2 = options.v4l2;
    if (options.expected_width > 0) v4l2.width = options.expected_width;
    if (options.expected_height > 0) v4l2.height = options.expected_height;
    try {
      return V4l2Camera(device, v4l2);
    } catch (const InvalidInput& e) {
      throw InvalidInput(std::string("--source v4l2:") + e.what());
    }
  }
  std::string device_;
  V4l2Camera camera_;
};

}  // namespace

SourceSpec parseSourceSpec(const std::string& text) {
  if (text == "lcm") return SourceSpec{SourceSpec::Kind::kLcm, ""};
  const std::size_t colon = text.find(':');
  const std::string kind = text.substr(0, colon), path = colon == std::string::npos ? "" : text.substr(colon + 1);
  SourceSpec spec;
  if (kind == "v4l2") {
    spec.kind = SourceSpec::Kind::kV4l2;
  } else if (kind == "video") {
    spec.kind = SourceSpec::Kind::kVideo;
  } else if (kind == "images") {
    spec.kind = SourceSpec::Kind::kImages;
  } else {
    throw InvalidInput("--source: '" + text + "' is not one of " + kForms);
  }
  if (path.empty()) throw InvalidInput("--source: '" + text + "' needs a path after '" + kind + ":'");
  if (spec.kind == SourceSpec::Kind::kVideo && !std::filesystem::is_regular_file(path)) {
    throw InvalidInput("--source " + text + ": no such file");
  }
  if (spec.kind == SourceSpec::Kind::kImages && path.find('%') == std::string::npos) {
    throw InvalidInput("--source " + text + ": the pattern needs a printf field such as %04d");
  }
  spec.path = path;
  return spec;
}

std::unique_ptr<FrameSource> openCaptureSource(const SourceSpec& spec, const FileSourceOptions& options) {
  switch (spec.kind) {
    case SourceSpec::Kind::kLcm:  // the bus's source: vine::nodes::openFrameSource
      throw InvalidInput("--source lcm: frames come from the bus, not a file or device");
    case SourceSpec::Kind::kV4l2: return std::make_unique<V4l2FrameSource>(spec.path, options);
    case SourceSpec::Kind::kVideo:
    case SourceSpec::Kind::kImages: return std::make_unique<FileFrameSource>(spec, options);
  }
  VINE_DEMAND(false);
  return nullptr;
}

}  // namespace vine::visp
