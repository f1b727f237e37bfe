#pragma once
// The paper's tracker hardware as a feature source (Sec. II-C: image processing on dedicated
// hardware at 30 Hz, the target reported to the control system over RS-232): a device on a
// serial line reports the target's fisheye pixel and validity once per frame; this node turns
// each report into an image_feature_t on VINE_FEATURE, exactly as TrackerNode does for its
// own trackers (undistorted normalised coordinates through the camera file), so the servo
// cannot tell the two apart. `vine-tracker --source serial:DEVICE`.
//
// Line protocol (ASCII, one line per camera frame, docs/tracker_and_servo.md):
//   $VTRK,<sequence>,<u_px>,<v_px>,<valid>,<quality>*HH\r\n
//     sequence  frame counter of the device (integer; gaps are counted, not fatal)
//     u_px v_px the target in the fisheye image [px], pixel centres at integers (ViSP)
//     valid     1 tracking, 0 lost (u, v then ignored)
//     quality   the device's confidence in [0, 1]
//     HH        NMEA checksum: two hex digits of the XOR of the characters between '$' and '*'
// Lines with a bad checksum, bad numbers, a pixel outside the image or more than 128 bytes are
// dropped and counted. No line for silence_timeout_ms: invalid features (target lost) at
// the camera rate, so the servo holds instead of acting on an old position.
#include <visp3/core/vpCameraParameters.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vine/bus/typed_channel.hpp"
#include "vine/nodes/serial_line.hpp"

namespace vine::nodes {

struct SerialTrackerReport {
  std::int64_t sequence = 0;
  double u_px = 0.0, v_px = 0.0;
  bool valid = false;
  double quality = 0.0;
};

/// The report in a checksummed line ("$VTRK,...*HH\r\n").
std::string serialTrackerLine(const SerialTrackerReport& report);
/// Parses a whole line (checksum included); nullopt if malformed or outside the image.
std::optional<SerialTrackerReport> parseSerialTrackerLine(const std::string& line, unsigned image_width,
                                                          unsigned image_height);

struct SerialFeatureOptions {
  std::string device;
  int baud = 115200;
  unsigned image_width = 640, image_height = 480;  // the camera file's
  int target_id = 0;
  double latency_ms = 0.0;          // frame_utime = arrival - latency (the device's own delay)
  double silence_timeout_ms = 100.0;
  double camera_rate_hz = 30.0;     // invalid features at this rate while silent
};

class SerialFeatureNode {
 public:
  SerialFeatureNode(const SerialFeatureOptions& options, const vpCameraParameters& camera, bus::MessageBus& bus);
  /// Reads what arrived; publishes one feature per report (or an invalid one while silent).
  /// True if a feature was published.
  bool step(std::int64_t now_us);
  std::int64_t published() const { return sequence_; }
  std::int64_t badLines() const { return bad_lines_ + splitter_.overlongLines(); }
  std::int64_t sequenceGaps() const { return sequence_gaps_; }
  const vine_lcm::image_feature_t& lastFeature() const { return feature_; }

 private:
  void publish(const SerialTrackerReport& report, std::int64_t frame_utime_us, std::int64_t now_us);

  SerialFeatureOptions options_;
  vpCameraParameters camera_;
  bus::MessageBus& bus_;
  SerialPort port_;
  LineSplitter splitter_{128};
  std::vector<std::uint8_t> bytes_;
  std::vector<std::string> lines_;
  vine_lcm::image_feature_t feature_{};
  std::int64_t sequence_ = 0, bad_lines_ = 0, sequence_gaps_ = 0;
  std::optional<std::int64_t> last_device_sequence_;
  std::int64_t last_report_us_ = -1, last_silent_publish_us_ = -1;
};

}  // namespace vine::nodes
