#include "vine/nodes/serial_feature_node.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "vine/nodes/tracker_node.hpp"

namespace vine::nodes {
namespace {

constexpr const char* kPrefix = "$VTRK,";

// The whole field is the number: strtod must end at the field's end, not at an embedded
// NUL (line noise "\0\0..." would otherwise read as 0; found by fuzz/serial_tracker_fuzz.cpp).
bool parseNumber(const std::string& field, double& out) {
  char* end = nullptr;
  out = std::strtod(field.c_str(), &end);
  return !field.empty() && end == field.c_str() + field.size() && std::isfinite(out);
}

std::vector<std::string> splitFields(const std::string& body) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = body.find(',', start);
    fields.push_back(body.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

}  // namespace

std::string serialTrackerLine(const SerialTrackerReport& r) {
  char body[128];
  std::snprintf(body, sizeof body, "VTRK,%lld,%.2f,%.2f,%d,%.2f", static_cast<long long>(r.sequence), r.u_px, r.v_px,
                r.valid ? 1 : 0, r.quality);
  return "$" + std::string(body) + "*" + checksumHex(body) + "\r\n";
}

std::optional<SerialTrackerReport> parseSerialTrackerLine(const std::string& line, unsigned width, unsigned height) {
  std::string body;
  if (line.rfind(kPrefix, 0) != 0 || !verifyChecksummed(line.substr(1), body)) return std::nullopt;
  const std::vector<std::string> f = splitFields(body);
  if (f.size() != 6) return std::nullopt;
  double values[5];
  for (int k = 0; k < 5; ++k) {
    if (!parseNumber(f[static_cast<std::size_t>(k) + 1], values[k])) return std::nullopt;
  }
  SerialTrackerReport r;
  // The sequence: a whole number a double holds exactly (so the cast below is defined).
  constexpr double kLargestExactInteger = 9007199254740992.0;  // 2^53
  if (values[0] != std::floor(values[0]) || std::abs(values[0]) > kLargestExactInteger) return std::nullopt;
  if (values[3] != 0.0 && values[3] != 1.0) return std::nullopt;
  if (values[4] < 0.0 || values[4] > 1.0) return std::nullopt;
  r.sequence = static_cast<std::int64_t>(values[0]);
  r.u_px = values[1];
  r.v_px = values[2];
  r.valid = values[3] == 1.0;
  r.quality = values[4];
  // A valid target lies in the image (pixel centres at integers: [-0.5, width - 0.5]).
  if (r.valid && (r.u_px < -0.5 || r.u_px > width - 0.5 || r.v_px < -0.5 || r.v_px > height - 0.5)) return std::nullopt;
  return r;
}

SerialFeatureNode::SerialFeatureNode(const SerialFeatureOptions& options, const vpCameraParameters& camera,
                                     bus::MessageBus& bus)
    : options_(options), camera_(camera), bus_(bus), port_(options.device, options.baud) {
  bytes_.reserve(4096);
}

void SerialFeatureNode::publish(const SerialTrackerReport& report, std::int64_t frame_utime_us, std::int64_t now_us) {
  vine_lcm::image_feature_t& f = feature_;
  f = vine_lcm::image_feature_t{};
  f.utime = now_us;
  f.frame_utime = frame_utime_us;
  f.sequence = ++sequence_;
  f.target_id = options_.target_id;
  if (report.valid) setFeaturePoint(camera_, visp::TrackedPoint{Eigen::Vector2d(report.u_px, report.v_px), report.quality}, f);
  bus::publish(bus_, bus::channels::kFeature, f);
}

bool SerialFeatureNode::step(std::int64_t now_us) {
  bytes_.clear();
  lines_.clear();
  port_.readAvailable(bytes_);
  splitter_.feed(bytes_.data(), bytes_.size(), lines_);
  bool published = false;
  for (const std::string& line : lines_) {
    const std::optional<SerialTrackerReport> r = parseSerialTrackerLine(line, options_.image_width, options_.image_height);
    if (!r) {
      ++bad_lines_;
      continue;
    }
    if (last_device_sequence_ && r->sequence != *last_device_sequence_ + 1) ++sequence_gaps_;
    last_device_sequence_ = r->sequence;
    last_report_us_ = now_us;
    publish(*r, now_us - static_cast<std::int64_t>(std::llround(options_.latency_ms * 1e3)), now_us);
    published = true;
  }
  const double silent_ms = last_report_us_ < 0 ? 1e9 : (now_us - last_report_us_) * 1e-3;
  const double period_us = 1e6 / options_.camera_rate_hz;
  if (!published && silent_ms > options_.silence_timeout_ms &&
      (last_silent_publish_us_ < 0 || now_us - last_silent_publish_us_ >= period_us)) {
    last_silent_publish_us_ = now_us;
    publish(SerialTrackerReport{}, now_us, now_us);  // lost: the device is silent
    published = true;
  }
  return published;
}

}  // namespace vine::nodes
