#include "vine/nodes/serial_valve_backend.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include "vine/number_text.hpp"

namespace vine::nodes {
namespace {

constexpr double kSensorMinKpa = -10.0, kSensorMaxKpa = 200.0;  // plausible gauge range

bool parseFields(const std::string& body, std::vector<double>& out) {
  out.clear();
  std::size_t start = body.find(',');
  while (start != std::string::npos) {
    const std::size_t end = body.find(',', start + 1);
    const std::string field = body.substr(start + 1, end == std::string::npos ? std::string::npos : end - start - 1);
    char* parse_end = nullptr;
    const double v = std::strtod(field.c_str(), &parse_end);
    if (field.empty() || *parse_end != '\0' || !std::isfinite(v)) return false;
    out.push_back(v);
    start = end;
  }
  return true;
}

}  // namespace

bool parsePressureLine(const std::string& body, PressureReading& reading) {
  std::vector<double> f;
  if (body.rfind("P,", 0) != 0 || !parseFields(body, f) || f.size() != 5) return false;
  for (int k = 1; k < 5; ++k) {
    if (f[k] < kSensorMinKpa || f[k] > kSensorMaxKpa) return false;
  }
  reading.spam_kpa = {f[1], f[2], f[3]};
  reading.main_tube_kpa = f[4];
  return true;
}

std::string valveLine(const ValveDrive& d) {
  char body[96];
  std::snprintf(body, sizeof body, "V,%.4f,%.4f,%.4f,%.4f", d.spam[0], d.spam[1], d.spam[2], d.main_tube);
  return withChecksum(body);
}

SerialValveBackend::SerialValveBackend(const std::string& device_path, int baud)
    : port_(device_path, baud) {}

void SerialValveBackend::poll(std::int64_t now_us) {
  bytes_.clear();
  lines_.clear();
  port_.readAvailable(bytes_);
  splitter_.feed(bytes_.data(), bytes_.size(), lines_);
  std::string body;
  for (const std::string& line : lines_) {
    PressureReading reading;
    if (!verifyChecksummed(line, body)) {
      ++dropped_;
    } else if (body == "OK,Z") {
      zero_acknowledged_ = true;
    } else if (parsePressureLine(body, reading)) {
      reading.utime = now_us;
      latest_ = reading;
      ++readings_received_;
    } else {
      ++dropped_;
    }
  }
}

void SerialValveBackend::write(const ValveDrive& drive, std::int64_t) {
  port_.writeText(valveLine(drive));
}

}  // namespace vine::nodes
