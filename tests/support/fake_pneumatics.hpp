#pragma once
// A small pneumatic plant for node tests: each chamber fills toward the supply pressure and
// vents toward ambient through a proportional valve (dp/dt = u k (p_supply - p) for u > 0,
// u k p for u < 0), and the valve board around it: the board's own firmware logic
// (firmware/valve_board/valve_board.c, compiled for the host) on a pseudo-terminal, with a
// host implementation of its hardware interface (MPX5100DP readings from the plant's
// pressures, valve duties into the plant, the UART as the pty).
#include <array>
#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "support/pseudo_terminal.hpp"
#include "valve_board.h"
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
  FakeValveBoard();
  ~FakeValveBoard() { stopRealTime(); }
  const std::string& devicePath() const { return pty_.devicePath(); }
  /// Reads the host's bytes (at most what `line_baud` carries in dt_s, if set), runs the
  /// firmware on them and its watchdog, advances the plant by dt_s.
  void step(double dt_s, double board_time_ms);
  void writeRaw(const std::string& text) { pty_.write(text); }
  /// Steps in real time (every 2 ms) on a background thread until stopped.
  void startRealTime();
  void stopRealTime();
  /// The UART's line rate [baud] (8N1) both ways: bytes beyond what it carries wait in the
  /// pty, as in a UART's buffers. 0: unlimited.
  int line_baud = 0;
  /// The board stops reading (a hung USB adapter): the host's output piles up in the pty.
  std::atomic<bool> stop_reading{false};
  FakePneumatics plant;
  nodes::ValveDrive last_drive;  // what the firmware drives (fill - vent duty)
  const vb_board& firmware() const { return board_; }
  // The firmware's counters, for the tests.
  int valveFrames() const { return static_cast<int>(board_.valve_frames); }
  int badFrames() const { return static_cast<int>(board_.bad_frames); }
  int zeroRequests() const { return static_cast<int>(board_.zero_frames + board_.zero_refused); }
  std::int64_t bytesReceived() const { return bytes_received_; }
  std::int64_t bytesSent() const { return bytes_sent_; }
  PseudoTerminal& pty() { return pty_; }

 private:
  static std::uint16_t readSensor(void* self, std::uint8_t channel);
  static void setValves(void* self, std::uint8_t channel, std::uint16_t fill, std::uint16_t vent);
  static void writeUart(void* self, const std::uint8_t* data, std::uint8_t size);

  PseudoTerminal pty_;
  vb_board board_{};
  double rx_credit_bytes_ = 0.0, tx_credit_bytes_ = 0.0;
  std::vector<std::uint8_t> tx_pending_;
  std::int64_t bytes_received_ = 0, bytes_sent_ = 0;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace vine::testing
