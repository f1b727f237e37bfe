#pragma once
// A small pneumatic plant for node tests: each chamber fills toward the supply pressure and
// vents toward ambient through a proportional valve (dp/dt = u k (p_supply - p) for u > 0,
// u k p for u < 0), and a fake valve board on a pseudo-terminal that speaks the board
// protocol around it (docs/valve_board_protocol.md).
#include <array>
#include <atomic>
#include <thread>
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
  // Faults the hardware check must find:
  int dead_valve = -1;                        // this valve does nothing
  std::array<double, 4> leak_per_s{};         // dp/dt = -leak p with the valve closed
  std::array<int, 2> swapped_sensors{-1, -1}; // these two sensors report each other's chamber

  void step(const nodes::ValveDrive& drive, double dt_s);
  double sensorReading(int channel) const;
};

/// The board side of a pseudo-terminal pair; the controller opens devicePath().
class FakeValveBoard {
 public:
  ~FakeValveBoard() { stopRealTime(); }
  const std::string& devicePath() const { return pty_.devicePath(); }
  /// Reads the host's lines, advances the plant by dt_s, writes one P line.
  void step(double dt_s, double board_time_ms);
  void writeRaw(const std::string& text) { pty_.write(text); }
  /// Steps in real time (every 2 ms) on a background thread until stopped.
  void startRealTime();
  void stopRealTime();
  FakePneumatics plant;
  nodes::ValveDrive last_drive;
  int valve_lines = 0, bad_lines = 0, zero_requests = 0;

 private:
  PseudoTerminal pty_;
  nodes::LineSplitter splitter_;
  int steps_since_host_line_ = 1000000;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace vine::testing
