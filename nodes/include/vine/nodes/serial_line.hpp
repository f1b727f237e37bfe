#pragma once
// A serial port (or pseudo-terminal) in raw mode, non-blocking, read as text lines or bytes.
#include <cstdint>
#include <string>
#include <vector>

namespace vine::nodes {

class SerialPort {
 public:
  /// Opens `path` raw at `baud` (ignored by pseudo-terminals). Throws vine::InvalidInput
  /// naming the path on failure.
  SerialPort(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  void writeBytes(const void* data, std::size_t size);
  void writeText(const std::string& text) { writeBytes(text.data(), text.size()); }
  /// Appends whatever is available now to `out` (non-blocking); returns bytes read.
  std::size_t readAvailable(std::vector<std::uint8_t>& out);
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::string path_;
};

/// Splits a byte stream into '\n'-terminated lines (without the '\n' or a trailing '\r').
/// Lines longer than max_line_bytes are discarded and counted (a babbling line can't grow
/// memory).
class LineSplitter {
 public:
  explicit LineSplitter(std::size_t max_line_bytes = 256) : max_line_bytes_(max_line_bytes) {}
  void feed(const std::uint8_t* data, std::size_t size, std::vector<std::string>& lines_out);
  std::int64_t overlongLines() const { return overlong_; }

 private:
  std::size_t max_line_bytes_;
  std::string partial_;
  bool discarding_ = false;
  std::int64_t overlong_ = 0;
};

/// NMEA-style checksum: two hex digits of the XOR of every character of `body`.
std::string checksumHex(const std::string& body);
/// "body*HH" -> body if the checksum matches, else empty optional-like "" with ok=false.
bool verifyChecksummed(const std::string& line, std::string& body_out);
std::string withChecksum(const std::string& body);

}  // namespace vine::nodes
