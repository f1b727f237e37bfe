#pragma once
// A small pneumatic plant for node tests: each chamber fills toward the supply pressure and
// vents toward ambient through a proportional valve (dp/dt = u k (p_supply - p) for u > 0,
// u k p for u < 0), and a fake valve board on a pseudo-terminal that speaks the board
// protocol around it (docs/valve_board_protocol.md).
#include <array>
#include <string>
#include <vector>

#include "support/pseudo_terminal.hpp"
#include "vine/nodes/serial_line.hpp"
#include "vine/nodes/valve_backend.hpp"

namespace vine::testing {

struct FakePneumatics {
  double supply_kpa = 30.0;
  double rate_per_s = 3.0;
  std::array<double, 4> pressure_kpa{};  // sPAMs 0..2, main tube 3

  void step(const nodes::ValveDrive& drive, double dt_s);
};

/// The board side of a pseudo-terminal pair; the controller opens devicePath().
class FakeValveBoard {
 public:
  const std::string& devicePath() const { return pty_.devicePath(); }
  /// Reads the host's lines, advances the plant by dt_s, writes one P line.
  void step(double dt_s, double board_time_ms);
  void writeRaw(const std::string& text) { pty_.write(text); }
  FakePneumatics plant;
  nodes::ValveDrive last_drive;
  int valve_lines = 0, bad_lines = 0, zero_requests = 0;

 private:
  PseudoTerminal pty_;
  nodes::LineSplitter splitter_;
};

}  // namespace vine::testing
