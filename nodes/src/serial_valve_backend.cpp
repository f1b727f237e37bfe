#include "vine/nodes/serial_valve_backend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vine/config_error.hpp"

namespace vine::nodes {
namespace {

constexpr double kSensorMinKpa = -10.0, kSensorMaxKpa = 200.0;  // plausible gauge range

std::string describeDirection(const char* name, int bytes, double rate_hz, double bits_per_s, int baud) {
  char text[160];
  std::snprintf(text, sizeof text, "%s %d B x %.0f Hz = %.0f bit/s (%.1f %% of %d baud)", name, bytes, rate_hz,
                bits_per_s, 100.0 * bits_per_s / baud, baud);
  return text;
}

}  // namespace

double SerialLinkBudget::worstUtilization() const {
  return std::max(hostBitsPerSecond(), boardBitsPerSecond()) / static_cast<double>(baud);
}

std::string SerialLinkBudget::describe() const {
  return describeDirection("host->board", host_frame_bytes, frame_rate_hz, hostBitsPerSecond(), baud) + ", " +
         describeDirection("board->host", board_frame_bytes, frame_rate_hz, boardBitsPerSecond(), baud);
}

SerialLinkBudget valveLinkBudget(int baud, double loop_rate_hz) {
  SerialLinkBudget b;
  b.baud = baud;
  b.frame_rate_hz = loop_rate_hz;
  return b;
}

void requireValveLinkFits(int baud, double loop_rate_hz) {
  if (baud <= 0) throw ConfigError("serial.baud", "must be > 0");
  const SerialLinkBudget b = valveLinkBudget(baud, loop_rate_hz);
  if (b.fits()) return;
  char limit[64];
  std::snprintf(limit, sizeof limit, "%.0f %%", 100.0 * kMaxLinkUtilization);
  throw ConfigError("serial.baud", "the valve link does not fit: " + b.describe() + "; at most " + limit +
                     " of the baud rate each way (8N1): raise serial.baud or lower loop_rate_hz");
}

std::size_t encodeValveFrame(const ValveDrive& drive, std::uint8_t sequence, std::uint8_t* out) {
  std::uint8_t payload[VB_VALVES_PAYLOAD];
  payload[0] = VB_TYPE_VALVES;
  payload[1] = sequence;
  for (int k = 0; k < VB_CHANNELS; ++k) {
    const double d = k < 3 ? drive.spam[static_cast<std::size_t>(k)] : drive.main_tube;
    const double clamped = std::isfinite(d) ? std::clamp(d, -1.0, 1.0) : -1.0;  // never NaN on the wire
    vb_put_i16(payload + 2 + 2 * k, static_cast<std::int16_t>(std::lround(clamped * VB_DRIVE_FULL_SCALE)));
  }
  return vb_encode_frame(payload, sizeof payload, out);
}

bool decodePressureFrame(const std::uint8_t* payload, std::size_t size, PressureReading& reading,
                         std::uint8_t& status) {
  if (size != VB_PRESSURES_PAYLOAD || payload[0] != VB_TYPE_PRESSURES) return false;
  double kpa[VB_CHANNELS];
  for (int k = 0; k < VB_CHANNELS; ++k) {
    kpa[k] = vb_get_i16(payload + 5 + 2 * k) / static_cast<double>(VB_PRESSURE_UNITS_PER_KPA);
    if (kpa[k] < kSensorMinKpa || kpa[k] > kSensorMaxKpa) return false;
  }
  reading.spam_kpa = {kpa[0], kpa[1], kpa[2]};
  reading.main_tube_kpa = kpa[3];
  status = payload[4];
  return true;
}

SerialValveBackend::SerialValveBackend(const std::string& device_path, int baud, double loop_rate_hz,
                                       const SerialLinkOptions& options)
    : budget_((requireValveLinkFits(baud, loop_rate_hz), valveLinkBudget(baud, loop_rate_hz))),
      options_(options),
      port_(device_path, baud) {
  vb_rx_init(&rx_);
  bytes_.reserve(4096);
}

void SerialValveBackend::poll(std::int64_t now_us) {
  bytes_.clear();
  port_.readAvailable(bytes_);
  for (std::uint8_t byte : bytes_) {
    const int r = vb_rx_push(&rx_, byte);
    if (r < 0) ++counters_.frames_bad;
    if (r <= 0) continue;
    PressureReading reading;
    std::uint8_t status = 0;
    if (decodePressureFrame(rx_.payload, rx_.size, reading, status)) {
      reading.utime = now_us;
      latest_ = reading;
      board_status_ = status;
      echoed_sequence_ = rx_.payload[1];
      ++counters_.frames_received;
    } else if (rx_.size == VB_ZEROED_PAYLOAD && rx_.payload[0] == VB_TYPE_ZEROED && rx_.payload[1] == zero_sequence_) {
      zero_acknowledged_ = true;
    } else {
      ++counters_.frames_bad;
    }
  }
}

bool SerialValveBackend::send(const std::uint8_t* frame, std::size_t size) {
  // More than two frames still queued in the driver: the link is behind; a stale frame
  // would only add latency, so this one is skipped.
  if (port_.outputQueued() > 2 * static_cast<std::size_t>(budget_.host_frame_bytes)) return false;
  if (resync_) {
    const std::uint8_t delimiter = 0;
    if (port_.writeWithin(&delimiter, 1, options_.write_timeout) != 1) return false;
    resync_ = false;
  }
  const std::size_t written = port_.writeWithin(frame, size, options_.write_timeout);
  if (written > 0 && written < size) resync_ = true;
  return written == size;
}

void SerialValveBackend::write(const ValveDrive& drive, std::int64_t now_us) {
  std::uint8_t frame[VB_MAX_FRAME];
  if (send(frame, encodeValveFrame(drive, ++sequence_, frame))) {
    ++counters_.frames_sent;
    last_frame_out_us_ = now_us;
  } else {
    ++counters_.frames_missed;
  }
  if (last_frame_out_us_ < 0) last_frame_out_us_ = now_us;  // the stall clock starts at the first try
  const bool stalled = (now_us - last_frame_out_us_) * 1e-3 > options_.stall_after_ms;
  if (stalled && !stalled_) ++counters_.stalls;
  stalled_ = stalled;
}

void SerialValveBackend::requestZero() {
  const std::uint8_t payload[VB_ZERO_PAYLOAD] = {VB_TYPE_ZERO, ++zero_sequence_};
  std::uint8_t frame[VB_MAX_FRAME];
  zero_acknowledged_ = false;
  send(frame, vb_encode_frame(payload, sizeof payload, frame));
}

}  // namespace vine::nodes
