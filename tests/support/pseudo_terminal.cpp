#include "support/pseudo_terminal.hpp"

#include <fcntl.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <stdexcept>

namespace vine::testing {

PseudoTerminal::PseudoTerminal() {
  master_fd_ = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);  // a process the test starts must not hold it
  if (master_fd_ < 0 || grantpt(master_fd_) != 0 || unlockpt(master_fd_) != 0) {
    throw std::runtime_error("cannot open a pseudo-terminal");
  }
  device_path_ = ptsname(master_fd_);
  fcntl(master_fd_, F_SETFL, fcntl(master_fd_, F_GETFL) | O_NONBLOCK);
  // Hold the device side open in raw mode from the start: no echo of what the fake writes
  // before the code under test opens it, and no EIO on the master meanwhile.
  slave_fd_ = open(device_path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  termios tio{};
  tcgetattr(slave_fd_, &tio);
  cfmakeraw(&tio);
  tcsetattr(slave_fd_, TCSANOW, &tio);
}

PseudoTerminal::~PseudoTerminal() {
  if (slave_fd_ >= 0) close(slave_fd_);
  if (master_fd_ >= 0) close(master_fd_);
}

std::vector<std::uint8_t> PseudoTerminal::readAvailable(std::size_t max_bytes) {
  std::vector<std::uint8_t> out;
  std::uint8_t buf[4096];
  ssize_t n;
  while (out.size() < max_bytes &&
         (n = ::read(master_fd_, buf, std::min(sizeof buf, max_bytes - out.size()))) > 0) {
    out.insert(out.end(), buf, buf + n);
  }
  return out;
}

void PseudoTerminal::hangUp() {
  if (slave_fd_ >= 0) close(slave_fd_);
  if (master_fd_ >= 0) close(master_fd_);
  slave_fd_ = master_fd_ = -1;
}

std::size_t PseudoTerminal::fillHostToDeviceBuffer() {
  const std::uint8_t zeros[256] = {};
  std::size_t total = 0;
  ssize_t n;
  while ((n = ::write(slave_fd_, zeros, sizeof zeros)) > 0) total += static_cast<std::size_t>(n);
  return total;
}

void PseudoTerminal::write(const void* data, std::size_t size) {
  // Like a UART with nobody listening: what the buffer cannot take is lost.
  if (::write(master_fd_, data, size) != static_cast<ssize_t>(size)) ++bytes_lost_;
}

}  // namespace vine::testing
