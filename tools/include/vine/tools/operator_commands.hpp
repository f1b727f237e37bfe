#pragma once
// The work of `vine op` (apps/vine/op_command.cpp holds its options): the operator's commands
// to a running robot on a bus (docs/channels.md, docs/system.md). Each message sent is handed
// to the report sink as one JSON object (what was sent, its channel and utime); operator tools
// number their messages by utime. Bad values throw vine::InvalidInput naming the option, and
// nothing is sent.
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "vine/bus/message_bus.hpp"

namespace vine::tools {

using OperatorReport = std::function<void(const nlohmann::json&)>;

// Each request's validate() throws vine::InvalidInput naming the option; the commands call it
// before sending anything, and a caller may call it before it even opens the bus.
struct GrowRequest {
  double rate_per_s = 0.0;      // d alpha / dt, >= 0
  double duration_s = 0.0;      // > 0: stop again after this long (0: keep growing)
  double when_aligned_s = 0.0;  // > 0: resuming after a stop; first wait this long for the servo to be aligned
  void validate() const;
};

struct VentRequest {
  bool reset = false;                 // leave the emergency state instead
  double confirm_timeout_ms = 500.0;  // > 0
  void validate() const;
};

struct ManualRequest {
  bool enable = true;
  double heading_rate_x = 0.0, heading_rate_y = 0.0;  // desired feature velocity [normalised units/s]
  double duration_s = 0.0;                            // >= 0: hold the rate this long (0: one message)
  void validate() const;
};

class OperatorCommands {
 public:
  OperatorCommands(bus::MessageBus& bus, OperatorReport report) : bus_(bus), report_(std::move(report)) {}

  void designatePixel(double u_px, double v_px);  // VINE_DESIGNATION
  void designateObject(int target_id);
  /// VINE_GROWTH_CMD. False when the servo was not aligned within when_aligned_s (nothing sent)
  /// or another sender (the valves' watchdog, the servo) stopped growth during duration_s; the
  /// reason is on stderr. Growth started with a duration is always stopped again.
  bool grow(const GrowRequest& request);
  void stopGrowing();
  /// VINE_EMERGENCY_VENT (or its reset), sent every 50 ms until a VINE_PRESSURE_STATE made
  /// after the first send shows it, or confirm_timeout_ms passes: false (the operator must act
  /// otherwise, e.g. cut the supply). The report has the count sent and the confirmation time.
  bool vent(const VentRequest& request);
  /// VINE_MANUAL. The servo counts a heading rate older than its manual_timeout_s (0.5 s) as
  /// zero, so a held rate is repeated at 20 Hz for duration_s.
  void manual(const ManualRequest& request);
  /// VINE_OPERATOR: pause, resume, next waypoint, recalibrate.
  void servoCommand(std::int8_t command, const std::string& name);

 private:
  template <typename T>
  std::int64_t send(const char* channel, const T& message, nlohmann::json report);
  bool waitUntilAligned(double wait_s);
  bool growFor(double duration_s, std::int64_t own_sequence);

  bus::MessageBus& bus_;
  OperatorReport report_;
};

}  // namespace vine::tools
