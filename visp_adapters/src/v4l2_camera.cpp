#include "vine/visp/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include "vine/demand.hpp"

namespace vine::visp {
namespace {

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

std::string fourccText(std::uint32_t f) {
  const char text[5] = {static_cast<char>(f & 0xFF), static_cast<char>((f >> 8) & 0xFF),
                        static_cast<char>((f >> 16) & 0xFF), static_cast<char>((f >> 24) & 0xFF), 0};
  return text;
}

std::uint32_t fourccOf(const std::string& name) {
  if (name == "YUYV") return V4L2_PIX_FMT_YUYV;
  if (name == "MJPG") return V4L2_PIX_FMT_MJPEG;
  throw InvalidInput("pixel_format: '" + name + "' is not one of YUYV, MJPG");
}

std::int64_t toMicros(const timespec& t) { return static_cast<std::int64_t>(t.tv_sec) * 1000000 + t.tv_nsec / 1000; }

}  // namespace

void V4l2Options::validate() const {
  fourccOf(pixel_format);
  if (input < 0) throw InvalidInput("input: must be >= 0");
  if (width == 0 || height == 0) throw InvalidInput("width/height: must be > 0");
  if (!(fps > 0.0) || !std::isfinite(fps)) throw InvalidInput("fps: must be finite and > 0");
  if (buffers < 2 || buffers > 32) throw InvalidInput("buffers: must be in 2..32");
}

V4l2Camera::V4l2Camera(const std::string& device, const V4l2Options& options) : device_(device) {
  options.validate();
  fd_ = ::open(device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw InvalidInput(device + ": cannot open: " + std::strerror(errno));
  try {
    configure(options);
    startStreaming(options.buffers);
  } catch (...) {
    close();
    throw;
  }
}

V4l2Camera::~V4l2Camera() { close(); }

void V4l2Camera::close() {
  if (fd_ < 0) return;
  if (streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(fd_, VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (auto& [start, length] : buffers_) munmap(start, length);
  buffers_.clear();
  ::close(fd_);
  fd_ = -1;
}

void V4l2Camera::configure(const V4l2Options& o) {
  const auto fail = [&](const std::string& what) { throw InvalidInput(device_ + ": " + what); };
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0) fail(std::string("not a V4L2 device (VIDIOC_QUERYCAP: ") + std::strerror(errno) + ")");
  const std::uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE)) fail("not a video capture device");
  if (!(caps & V4L2_CAP_STREAMING)) fail("does not stream (no V4L2_CAP_STREAMING)");
  settings_.driver = reinterpret_cast<const char*>(cap.driver);
  settings_.card = reinterpret_cast<const char*>(cap.card);

  int input = o.input;
  int read_input = -1;
  if (xioctl(fd_, VIDIOC_S_INPUT, &input) != 0) {
    // A driver without input selection (ENOTTY) has the one input 0.
    if (errno != ENOTTY || o.input != 0) fail("input " + std::to_string(o.input) + " refused: " + std::strerror(errno));
    read_input = 0;
  } else if (xioctl(fd_, VIDIOC_G_INPUT, &read_input) != 0 || read_input != o.input) {
    fail("input reads back as " + std::to_string(read_input) + ", not " + std::to_string(o.input));
  }
  v4l2_input in{};
  in.index = static_cast<std::uint32_t>(read_input);
  if (xioctl(fd_, VIDIOC_ENUMINPUT, &in) == 0) settings_.input_name = reinterpret_cast<const char*>(in.name);
  settings_.input = read_input;

  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = o.width;
  fmt.fmt.pix.height = o.height;
  fmt.fmt.pix.pixelformat = fourccOf(o.pixel_format);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &fmt) != 0) fail(std::string("VIDIOC_S_FMT: ") + std::strerror(errno));
  v4l2_format got{};
  got.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_G_FMT, &got) != 0) fail(std::string("VIDIOC_G_FMT: ") + std::strerror(errno));
  fourcc_ = got.fmt.pix.pixelformat;
  settings_.pixel_format = fourccText(fourcc_);
  settings_.width = got.fmt.pix.width;
  settings_.height = got.fmt.pix.height;
  if (fourcc_ != fourccOf(o.pixel_format)) fail("pixel format " + o.pixel_format + " refused: the driver gives " + settings_.pixel_format);
  if (settings_.width != o.width || settings_.height != o.height) {
    fail("delivers " + std::to_string(settings_.width) + "x" + std::to_string(settings_.height) + ", not the camera file's " +
         std::to_string(o.width) + "x" + std::to_string(o.height) + " (image_width/image_height)");
  }

  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parm.parm.capture.timeperframe.numerator = 1000;
  parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(o.fps * 1000.0));
  if (xioctl(fd_, VIDIOC_S_PARM, &parm) != 0) fail(std::string("VIDIOC_S_PARM (frame rate): ") + std::strerror(errno));
  v4l2_streamparm read_parm{};
  read_parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_G_PARM, &read_parm) != 0 || read_parm.parm.capture.timeperframe.numerator == 0) {
    fail("frame rate cannot be read back (VIDIOC_G_PARM)");
  }
  const v4l2_fract t = read_parm.parm.capture.timeperframe;
  settings_.fps = static_cast<double>(t.denominator) / static_cast<double>(t.numerator);
  if (std::abs(settings_.fps - o.fps) > 0.01 * o.fps) {
    fail("frame rate " + std::to_string(o.fps) + " fps refused: the driver gives " + std::to_string(settings_.fps));
  }
}

void V4l2Camera::startStreaming(int buffers) {
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) != 0 || req.count < 2) {
    throw InvalidInput(device_ + ": cannot get capture buffers (VIDIOC_REQBUFS: " + std::strerror(errno) + ")");
  }
  for (std::uint32_t k = 0; k < req.count; ++k) {
    v4l2_buffer buf{};
    buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buf.memory = V4L2_MEMORY_MMAP;
    buf.index = k;
    if (xioctl(fd_, VIDIOC_QUERYBUF, &buf) != 0) throw InvalidInput(device_ + ": VIDIOC_QUERYBUF failed");
    void* start = mmap(nullptr, buf.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buf.m.offset);
    if (start == MAP_FAILED) throw InvalidInput(device_ + ": cannot map a capture buffer");
    buffers_.emplace_back(start, buf.length);
    settings_.monotonic_timestamps = (buf.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
    if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0) throw InvalidInput(device_ + ": VIDIOC_QBUF failed");
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0) {
    throw InvalidInput(device_ + ": cannot start streaming (VIDIOC_STREAMON: " + std::strerror(errno) + ")");
  }
  streaming_ = true;
}

bool V4l2Camera::decode(const std::uint8_t* data, std::size_t size, vpImage<unsigned char>& grey) {
  grey.resize(settings_.height, settings_.width);
  if (fourcc_ == V4L2_PIX_FMT_YUYV) {  // Y0 U Y1 V: every other byte is luma
    const std::size_t n = static_cast<std::size_t>(settings_.width) * settings_.height;
    if (size < 2 * n) return false;
    for (std::size_t k = 0; k < n; ++k) grey.bitmap[k] = data[2 * k];
    return true;
  }
  // Decoded straight into the image's storage (a header over it: no allocation per frame).
  cv::Mat out(static_cast<int>(settings_.height), static_cast<int>(settings_.width), CV_8UC1, grey.bitmap);
  const cv::Mat jpeg(1, static_cast<int>(size), CV_8UC1, const_cast<std::uint8_t*>(data));
  try {
    cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE, &out);
  } catch (const cv::Exception&) {
    return false;
  }
  // imdecode reallocates `out` if the frame had another size: then it is not ours.
  return out.data == grey.bitmap && !out.empty();
}

bool V4l2Camera::grab(vpImage<unsigned char>& grey, std::int64_t& capture_utime_us, int timeout_ms) {
  pollfd pfd{fd_, POLLIN, 0};
  const int ready = ::poll(&pfd, 1, timeout_ms);
  if (ready <= 0) return false;
  if (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) throw std::runtime_error(device_ + ": the camera stopped (unplugged?)");
  v4l2_buffer buf{};
  buf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buf.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_DQBUF, &buf) != 0) {
    if (errno == EAGAIN) return false;
    throw std::runtime_error(device_ + ": VIDIOC_DQBUF: " + std::strerror(errno));
  }
  timespec mono{}, real{};
  clock_gettime(CLOCK_MONOTONIC, &mono);
  clock_gettime(CLOCK_REALTIME, &real);
  const std::int64_t stamp_us = static_cast<std::int64_t>(buf.timestamp.tv_sec) * 1000000 + buf.timestamp.tv_usec;
  // The driver's capture time (monotonic) on the system clock; a driver without monotonic
  // stamps: the dequeue time.
  capture_utime_us = settings_.monotonic_timestamps && stamp_us > 0 ? stamp_us + (toMicros(real) - toMicros(mono))
                                                                     : toMicros(real);
  const bool ok = (buf.flags & V4L2_BUF_FLAG_ERROR) == 0 &&
                  decode(static_cast<const std::uint8_t*>(buffers_[buf.index].first), buf.bytesused, grey);
  if (xioctl(fd_, VIDIOC_QBUF, &buf) != 0) throw std::runtime_error(device_ + ": VIDIOC_QBUF: " + std::strerror(errno));
  if (!ok) ++corrupt_;
  return ok;
}

}  // namespace vine::visp
