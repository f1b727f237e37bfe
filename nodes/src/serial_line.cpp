#include "vine/nodes/serial_line.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "vine/demand.hpp"

namespace vine::nodes {
namespace {

using SteadyClock = std::chrono::steady_clock;

speed_t baudConstant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    default: throw InvalidInput("baud: " + std::to_string(baud) + " is not a standard rate");
  }
}

std::string errnoText(const std::string& call) { return call + ": " + std::strerror(errno); }

}  // namespace

SerialPort::SerialPort(const std::string& path, int baud) : path_(path) {
  const speed_t speed = baudConstant(baud);
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw InvalidInput(path + ": cannot open serial port: " + std::strerror(errno));
  termios tio{};
  std::string failure;
  if (tcgetattr(fd_, &tio) != 0) {
    failure = "not a serial port (" + errnoText("tcgetattr") + ")";
  } else {
    cfmakeraw(&tio);
    tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    termios read_back{};
    if (cfsetispeed(&tio, speed) != 0 || cfsetospeed(&tio, speed) != 0) {
      failure = errnoText("cfsetspeed");
    } else if (tcsetattr(fd_, TCSANOW, &tio) != 0) {
      failure = "cannot set raw mode at " + std::to_string(baud) + " baud (" + errnoText("tcsetattr") + ")";
    } else if (tcgetattr(fd_, &read_back) != 0) {
      failure = errnoText("tcgetattr");
    } else if (cfgetospeed(&read_back) != speed || (read_back.c_lflag & ICANON) != 0) {
      // tcsetattr succeeds if any one setting took: read back what matters.
      failure = "the driver did not take " + std::to_string(baud) + " baud raw mode";
    }
  }
  if (!failure.empty()) {
    ::close(fd_);
    fd_ = -1;
    throw InvalidInput(path + ": " + failure);
  }
  tcflush(fd_, TCIOFLUSH);  // nothing stale from before we opened it
}

SerialPort::~SerialPort() {
  if (fd_ < 0) return;
  const auto deadline = SteadyClock::now() + std::chrono::milliseconds(20);
  while (outputQueued() > 0 && SteadyClock::now() < deadline) usleep(1000);
  tcflush(fd_, TCOFLUSH);
  ::close(fd_);
}

std::size_t SerialPort::writeWithin(const void* data, std::size_t size, std::chrono::microseconds timeout) {
  const auto deadline = SteadyClock::now() + timeout;
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd_, p + written, size - written);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
    }
    const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline - SteadyClock::now()).count();
    if (left <= 0) break;
    pollfd pfd{fd_, POLLOUT, 0};
    const int timeout_ms = static_cast<int>((left + 999) / 1000);
    if (::poll(&pfd, 1, timeout_ms) == 0) break;  // (EINTR: loop and re-check the deadline)
    if (pfd.revents & (POLLERR | POLLHUP | POLLNVAL)) {
      throw std::runtime_error(path_ + ": the device hung up");
    }
  }
  return written;
}

bool SerialPort::writeBytes(const void* data, std::size_t size) {
  return writeWithin(data, size, std::chrono::milliseconds(10)) == size;
}

std::size_t SerialPort::readAvailable(std::vector<std::uint8_t>& out, std::size_t max_bytes) {
  std::size_t total = 0;
  std::uint8_t buf[512];
  while (total < max_bytes) {
    const ssize_t n = ::read(fd_, buf, std::min(sizeof buf, max_bytes - total));
    if (n <= 0) break;
    out.insert(out.end(), buf, buf + n);
    total += static_cast<std::size_t>(n);
  }
  return total;
}

std::size_t SerialPort::outputQueued() const {
  int queued = 0;
  if (ioctl(fd_, TIOCOUTQ, &queued) != 0 || queued < 0) return 0;
  return static_cast<std::size_t>(queued);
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
