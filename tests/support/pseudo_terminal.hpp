#pragma once
// The device side of a pseudo-terminal pair, for fake serial hardware in tests: the code
// under test opens devicePath() like a real serial port.
#include <cstdint>
#include <string>
#include <vector>

namespace vine::testing {

class PseudoTerminal {
 public:
  PseudoTerminal();
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;
  const std::string& devicePath() const { return device_path_; }
  /// Everything the host has written so far (non-blocking).
  std::vector<std::uint8_t> readAvailable();
  void write(const void* data, std::size_t size);
  void write(const std::string& text) { write(text.data(), text.size()); }
  std::int64_t writesLost() const { return bytes_lost_; }

 private:
  int master_fd_ = -1;
  int slave_fd_ = -1;
  std::string device_path_;
  std::int64_t bytes_lost_ = 0;
};

}  // namespace vine::testing
