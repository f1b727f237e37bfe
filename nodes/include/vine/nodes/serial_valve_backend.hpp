#pragma once
// Valve backend for the microcontroller valve board (docs/valve_board_protocol.md): binary
// frames with a CRC-16, COBS-delimited, encoded and decoded by the board's own code
// (firmware/valve_board/vb_protocol.h). Every control period the host sends one valve frame
// (14 bytes) and the board answers with one pressure frame (17 bytes).
//
// The link budget (why binary frames): at 500 Hz the text lines of the first protocol
// (33-37 bytes) needed up to 185 kbit/s where 115200 baud carries 115.2; the frames need
// 70 kbit/s host to board and 85 kbit/s board to host (8N1: 10 bits a byte), 61 % and 74 %
// of 115200. valveLinkBudget() computes this for the configured baud and loop rate and the
// backend refuses a configuration above kMaxLinkUtilization, naming the numbers.
//
// A link that cannot hang: a frame is written with a deadline (SerialPort::writeWithin); a
// frame that did not go out in time, or a driver queue more than two frames behind, is a
// missed frame, and no frame written for stall_after_ms makes linkStalled() true (the valve
// controller reports pressure_state_t::FAULT_LINK_STALLED and vents; the board's own 100 ms watchdog vents on
// its side). A frame cut short is followed by a lone delimiter so the board resynchronises.
#include <chrono>
#include <memory>

#include "vb_protocol.h"
#include "vine/nodes/serial_line.hpp"
#include "vine/nodes/valve_backend.hpp"

namespace vine::nodes {

inline constexpr double kMaxLinkUtilization = 0.8;  // of the baud rate, each direction

struct SerialLinkBudget {
  int baud = 0;
  double frame_rate_hz = 0.0;                     // valve frames (= pressure frames) per second
  int host_frame_bytes = vb_wire_bytes(VB_VALVES_PAYLOAD);
  int board_frame_bytes = vb_wire_bytes(VB_PRESSURES_PAYLOAD);
  double hostBitsPerSecond() const { return host_frame_bytes * kUartBitsPerByte * frame_rate_hz; }
  double boardBitsPerSecond() const { return board_frame_bytes * kUartBitsPerByte * frame_rate_hz; }
  double worstUtilization() const;
  bool fits() const { return worstUtilization() <= kMaxLinkUtilization; }
  /// "host->board 14 B x 500 Hz = 70000 bit/s (60.8 % of 115200 baud), board->host ..."
  std::string describe() const;
};

SerialLinkBudget valveLinkBudget(int baud, double loop_rate_hz);
/// Throws vine::InvalidInput ("serial.baud: ...") naming the numbers if the budget does not fit.
void requireValveLinkFits(int baud, double loop_rate_hz);

struct SerialLinkOptions {
  std::chrono::microseconds write_timeout{1000};  // per frame
  double stall_after_ms = 20.0;                   // no frame out for this long: stalled
};

/// Encodes one valve frame (drives clamped to [-1, 1], NaN as a full vent) into `out` (room
/// for VB_MAX_FRAME bytes); returns its length.
std::size_t encodeValveFrame(const ValveDrive& drive, std::uint8_t sequence, std::uint8_t* out);
/// Decodes a pressure frame's payload; false if it is not one or a pressure is outside
/// the plausible gauge range [-10, 200] kPa.
bool decodePressureFrame(const std::uint8_t* payload, std::size_t size, PressureReading& reading_out,
                         std::uint8_t& status_out);

struct SerialLinkCounters {
  std::int64_t frames_sent = 0;
  std::int64_t frames_missed = 0;     // not (fully) written: queue behind or deadline passed
  std::int64_t frames_received = 0;   // valid pressure frames
  std::int64_t frames_bad = 0;        // CRC, length, type or range
  std::int64_t stalls = 0;            // times the link became stalled
};

class SerialValveBackend final : public ValveBackend {
 public:
  /// Throws vine::InvalidInput if the link budget at `baud` and `loop_rate_hz` does not fit.
  SerialValveBackend(const std::string& device_path, int baud, double loop_rate_hz,
                     const SerialLinkOptions& options = {});
  void poll(std::int64_t now_us) override;
  std::optional<PressureReading> latestReading() const override { return latest_; }
  void write(const ValveDrive& drive, std::int64_t now_us) override;
  std::int64_t droppedReadings() const override { return counters_.frames_bad; }
  bool linkStalled() const override { return stalled_; }
  void requestZero();
  std::int64_t readingsReceived() const { return counters_.frames_received; }
  bool zeroAcknowledged() const { return zero_acknowledged_; }
  /// The board's own watchdog had vented at its last pressure frame.
  bool boardVented() const { return (board_status_ & VB_STATUS_WATCHDOG_VENTED) != 0; }
  const SerialLinkCounters& counters() const { return counters_; }
  /// Sequence of the last valve frame written, and the one the newest pressure frame
  /// answered (8-bit, wrapping): their difference is the link's lag in frames.
  std::uint8_t lastSentSequence() const { return sequence_; }
  std::uint8_t lastEchoedSequence() const { return echoed_sequence_; }
  const SerialLinkBudget& budget() const { return budget_; }

 private:
  bool send(const std::uint8_t* frame, std::size_t size);

  SerialLinkBudget budget_;
  SerialLinkOptions options_;
  SerialPort port_;
  vb_rx rx_{};
  std::vector<std::uint8_t> bytes_;
  std::optional<PressureReading> latest_;
  SerialLinkCounters counters_;
  std::uint8_t sequence_ = 0;
  std::uint8_t board_status_ = 0;
  std::uint8_t echoed_sequence_ = 0;
  std::uint8_t zero_sequence_ = 0;
  bool zero_acknowledged_ = false;
  bool resync_ = false;                 // the last frame was cut short
  bool stalled_ = false;
  std::int64_t last_frame_out_us_ = -1;
};

}  // namespace vine::nodes
