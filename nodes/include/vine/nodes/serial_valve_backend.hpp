#pragma once
// Valve backend for the microcontroller valve board (docs/valve_board_protocol.md):
//   host -> board   V,<s1>,<s2>,<s3>,<m>*HH      valve drives in [-1, 1], every control period
//                   Z*HH                         zero the pressure sensors at ambient
//   board -> host   P,<board_ms>,<p1>,<p2>,<p3>,<pm>*HH   gauge pressures [kPa], >= 200 Hz
//                   OK,Z*HH                      sensors zeroed
// HH: two hex digits, XOR of every character before '*'. Bad lines are dropped and counted.
#include <memory>

#include "vine/nodes/serial_line.hpp"
#include "vine/nodes/valve_backend.hpp"

namespace vine::nodes {

/// Parses "P,<ms>,<p1>,<p2>,<p3>,<pm>" (checksum already removed); false if malformed.
bool parsePressureLine(const std::string& body, PressureReading& reading_out);
std::string valveLine(const ValveDrive& drive);

class SerialValveBackend final : public ValveBackend {
 public:
  SerialValveBackend(const std::string& device_path, int baud);
  void poll(std::int64_t now_us) override;
  std::optional<PressureReading> latestReading() const override { return latest_; }
  void write(const ValveDrive& drive, std::int64_t now_us) override;
  std::int64_t droppedReadings() const override { return dropped_ + splitter_.overlongLines(); }
  void requestZero() { port_.writeText(withChecksum("Z")); }
  std::int64_t readingsReceived() const { return readings_received_; }
  bool zeroAcknowledged() const { return zero_acknowledged_; }

 private:
  SerialPort port_;
  LineSplitter splitter_;
  std::vector<std::uint8_t> bytes_;
  std::vector<std::string> lines_;
  std::optional<PressureReading> latest_;
  std::int64_t dropped_ = 0;
  std::int64_t readings_received_ = 0;
  bool zero_acknowledged_ = false;
};

}  // namespace vine::nodes
