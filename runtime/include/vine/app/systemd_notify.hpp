#pragma once
// systemd's service notification (sd_notify(3)): "READY=1" once running, "WATCHDOG=1" from the
// loop so that a unit with WatchdogSec= restarts a process whose loop stopped. A datagram to
// the AF_UNIX socket named by $NOTIFY_SOCKET; without that variable (not under systemd, or no
// Type=notify) nothing is sent. Written by hand after systemd's documented, stable protocol
// (sd_notify(3), "Notes") rather than linking libsystemd into the safety process.
#include <chrono>
#include <string>

namespace vine::app {

class SystemdNotifier {
 public:
  SystemdNotifier();
  ~SystemdNotifier();
  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;

  bool enabled() const { return fd_ >= 0; }
  /// Sends `state` (e.g. "READY=1"); false if not enabled or the send failed.
  bool notify(const std::string& state);
  /// "WATCHDOG=1" at most every `interval` (call it every loop step).
  void watchdogPing(std::chrono::milliseconds interval = std::chrono::milliseconds(100));

 private:
  int fd_ = -1;
  std::string address_;
  std::chrono::steady_clock::time_point last_ping_{};
};

}  // namespace vine::app
