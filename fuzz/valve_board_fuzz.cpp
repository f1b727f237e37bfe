// The board's firmware (firmware/valve_board/valve_board.h) on any byte stream from the host,
// one byte per millisecond with the watchdog ticked between bytes. What must hold whatever
// arrives: each valve's duty within [0, full scale], never a channel's fill and vent open at
// once, and after VB_WATCHDOG_MS without a valid valve frame every fill valve closed.
// Seeds: valve and zero frames the host sends (corpus/valve_board).
#include <array>

#include "fuzz_target.hpp"
#include "valve_board.h"

namespace {

struct BoardSide {
  std::array<std::uint16_t, VB_CHANNELS> fill{}, vent{};
  static std::uint16_t readSensor(void*, std::uint8_t channel) { return static_cast<std::uint16_t>(700 + 40 * channel); }
  static void setValves(void* self, std::uint8_t channel, std::uint16_t fill, std::uint16_t vent) {
    if (channel >= VB_CHANNELS || fill > VB_DRIVE_FULL_SCALE || vent > VB_DRIVE_FULL_SCALE || (fill > 0 && vent > 0))
      __builtin_trap();
    auto* side = static_cast<BoardSide*>(self);
    side->fill[channel] = fill;
    side->vent[channel] = vent;
  }
  static void write(void*, const std::uint8_t* bytes, std::uint8_t size) {
    if (size > VB_MAX_FRAME || (size > 0 && bytes[size - 1] != 0)) __builtin_trap();  // whole frames only
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  BoardSide side;
  const vb_hal hal{&side, &BoardSide::readSensor, &BoardSide::setValves, &BoardSide::write};
  vb_board board;
  vb_init(&board, &hal);
  std::uint16_t now_ms = 0;
  std::uint32_t valve_frames = 0;
  std::uint16_t last_valid_ms = 0;
  for (std::size_t i = 0; i < size; ++i) {
    now_ms = static_cast<std::uint16_t>(now_ms + 1);
    vb_receive(&board, data[i], now_ms);
    if (board.valve_frames != valve_frames) {
      valve_frames = board.valve_frames;
      last_valid_ms = now_ms;
    }
    vb_tick(&board, now_ms);
    const bool silent = valve_frames == 0 || static_cast<std::uint16_t>(now_ms - last_valid_ms) > VB_WATCHDOG_MS;
    if (silent)
      for (std::uint16_t fill : side.fill)
        if (fill != 0) __builtin_trap();
  }
  return 0;
}
