#include "vine/nodes/serial_line.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "vine/demand.hpp"

namespace vine::nodes {
namespace {

speed_t baudConstant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: throw InvalidInput("baud: " + std::to_string(baud) + " is not a standard rate");
  }
}

}  // namespace

SerialPort::SerialPort(const std::string& path, int baud) : path_(path) {
  const speed_t speed = baudConstant(baud);
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd_ < 0) throw InvalidInput(path + ": cannot open serial port: " + std::strerror(errno));
  termios tio{};
  if (tcgetattr(fd_, &tio) == 0) {
    cfmakeraw(&tio);
    cfsetispeed(&tio, speed);
    cfsetospeed(&tio, speed);
    tio.c_cflag |= CLOCAL | CREAD;
    tcsetattr(fd_, TCSANOW, &tio);
  }
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

void SerialPort::writeBytes(const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
}

std::size_t SerialPort::readAvailable(std::vector<std::uint8_t>& out) {
  std::size_t total = 0;
  std::uint8_t buf[512];
  while (true) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n <= 0) break;
    out.insert(out.end(), buf, buf + n);
    total += static_cast<std::size_t>(n);
  }
  return total;
}

void LineSplitter::feed(const std::uint8_t* data, std::size_t size, std::vector<std::string>& lines) {
  for (std::size_t k = 0; k < size; ++k) {
    const char c = static_cast<char>(data[k]);
    if (c == '\n') {
      if (!discarding_) {
        if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
        lines.push_back(partial_);
      }
      partial_.clear();
      discarding_ = false;
    } else if (!discarding_) {
      partial_.push_back(c);
      if (partial_.size() > max_line_bytes_) {
        ++overlong_;
        discarding_ = true;
        partial_.clear();
      }
    }
  }
}

std::string checksumHex(const std::string& body) {
  unsigned char x = 0;
  for (char c : body) x ^= static_cast<unsigned char>(c);
  char hex[3];
  std::snprintf(hex, sizeof hex, "%02X", x);
  return hex;
}

std::string withChecksum(const std::string& body) { return body + "*" + checksumHex(body) + "\n"; }

bool verifyChecksummed(const std::string& line, std::string& body_out) {
  const std::size_t star = line.rfind('*');
  if (star == std::string::npos || star + 3 != line.size()) return false;
  body_out = line.substr(0, star);
  return checksumHex(body_out) == line.substr(star + 1);
}

}  // namespace vine::nodes
