#pragma once
// A fake Bosch BNO055 on a pseudo-terminal: answers the UART register protocol (chip id,
// mode and unit writes, the 0x20..0x35 data burst) with a gravity vector the test sets.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <atomic>
#include <thread>

#include "support/pseudo_terminal.hpp"

namespace vine::testing {

class FakeBno055 {
 public:
  const std::string& devicePath() const { return pty_.devicePath(); }
  ~FakeBno055() { stopRealTime(); }
  /// Answers every complete request received so far.
  void step();
  /// Answers in real time (polling every 1 ms) on a background thread until stopped.
  void startRealTime();
  void stopRealTime();
  Eigen::Vector3d gravity_mps2{0.0, 0.0, 9.81};
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  std::uint8_t calib_stat = 0xFF;  // all 3s
  bool corrupt_next_burst = false;
  std::uint8_t mode = 0x00;
  int bursts_sent = 0;

 private:
  void answer(const std::vector<std::uint8_t>& request);
  PseudoTerminal pty_;
  std::vector<std::uint8_t> pending_;
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace vine::testing
