// The host's end of the valve board link (firmware/valve_board/vb_protocol.h's receiver and
// nodes/serial_valve_backend.hpp's pressure-frame decoder, as SerialValveBackend::poll runs
// them) on any byte stream from the wire. A decoded reading is always a plausible gauge
// pressure. Seeds: frames the board sends (corpus/valve_link_host).
#include <cmath>

#include "fuzz_target.hpp"
#include "vb_protocol.h"
#include "vine/nodes/serial_valve_backend.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vb_rx rx;
  vb_rx_init(&rx);
  for (std::size_t i = 0; i < size; ++i) {
    if (vb_rx_push(&rx, data[i]) <= 0) continue;
    if (rx.size > VB_MAX_PAYLOAD) __builtin_trap();
    vine::nodes::PressureReading reading;
    std::uint8_t status = 0;
    if (!vine::nodes::decodePressureFrame(rx.payload, rx.size, reading, status)) continue;
    for (double kpa : {reading.spam_kpa[0], reading.spam_kpa[1], reading.spam_kpa[2], reading.main_tube_kpa})
      if (!std::isfinite(kpa) || kpa < -10.0 || kpa > 200.0) __builtin_trap();
  }
  return 0;
}
