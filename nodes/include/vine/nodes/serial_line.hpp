#pragma once
// A serial port (or pseudo-terminal) in raw mode that can never hang its caller:
//   - opened O_NONBLOCK (no wait for a carrier), its terminal settings set and read back
//     (tcgetattr/tcsetattr checked: a path that is not a serial port, or a rate the driver
//     does not take, is an error naming the path and the call);
//   - writes never wait longer than their deadline: when the kernel's output buffer is full
//     (the other end stopped reading, a USB adapter unplugged), write() returns EAGAIN and
//     poll() waits for room only until the deadline; the caller learns how much went out;
//   - reads take what is there, at most max_bytes per call (a babbling device cannot keep
//     the caller in a read loop);
//   - closing drains for at most 20 ms and then discards unsent output, so close() cannot
//     block for the driver's closing_wait (30 s on many UARTs).
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace vine::nodes {

class SerialPort {
 public:
  /// Opens `path` raw (8N1, no flow control) at `baud` (a pseudo-terminal keeps the setting
  /// but ignores it). Throws vine::InvalidInput naming the path on failure.
  SerialPort(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Writes as much of `data` as the port takes before `timeout`; returns the bytes written
  /// (< size: the link did not drain in time). Throws std::runtime_error on an I/O error
  /// other than a full buffer (the device is gone).
  std::size_t writeWithin(const void* data, std::size_t size, std::chrono::microseconds timeout);
  /// writeWithin with a 10 ms deadline, for low-rate request/response devices (BNO055).
  bool writeBytes(const void* data, std::size_t size);
  bool writeText(const std::string& text) { return writeBytes(text.data(), text.size()); }
  /// Appends what is available now to `out` (non-blocking), at most `max_bytes`; returns
  /// the bytes read.
  std::size_t readAvailable(std::vector<std::uint8_t>& out, std::size_t max_bytes = 4096);
  /// Bytes written but not yet sent by the driver (TIOCOUTQ; 0 where the driver does not
  /// say, as on pseudo-terminals).
  std::size_t outputQueued() const;
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

/// Bits on the wire per byte of an 8N1 UART (start bit, 8 data bits, stop bit).
inline constexpr int kUartBitsPerByte = 10;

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
