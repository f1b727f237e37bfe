#pragma once
// The device side of a pseudo-terminal pair, for fake serial hardware in tests: the code
// under test opens devicePath() like a real serial port.
#include <cstdint>
#include <cstddef>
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
  /// What the host has written so far (non-blocking), at most max_bytes.
  std::vector<std::uint8_t> readAvailable(std::size_t max_bytes = SIZE_MAX);
  /// Fills the host-to-device buffer until the kernel takes no more (as if the device had
  /// stopped reading long ago); returns the bytes it took. Writes 0x00, a frame delimiter.
  std::size_t fillHostToDeviceBuffer();
  /// Closes the device side (a USB adapter unplugged): the host's reads and writes fail.
  void hangUp();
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
