#pragma once
// The servo's growth words on VINE_GROWTH_CMD (growth_command_t KIND_HOLD and KIND_RELEASE)
// are repeated with their sequence every kGrowthWordRepeatUs, so that a lost datagram (UDP
// under load, bus::LossyBus) cannot leave growth held, or released, for the rest of a run. A
// receiver applies each word once: a repeat must not undo an operator's newer rate.
#include <cstdint>

#include "vine_lcm/growth_command_t.hpp"

namespace vine::bus {

inline constexpr std::int64_t kGrowthWordRepeatUs = 500'000;

/// Whether a growth command is to be applied: every rate; a hold or release unless it repeats
/// the last word applied (same sequence and kind; a restarted servo counts from 1 again, and
/// its words differ from the last one's in sequence or kind, except a hold repeating a hold).
class GrowthWordFilter {
 public:
  bool isNew(const vine_lcm::growth_command_t& m) {
    const bool word = m.kind == vine_lcm::growth_command_t::KIND_HOLD || m.kind == vine_lcm::growth_command_t::KIND_RELEASE;
    if (!word) return true;
    if (m.sequence == last_sequence_ && m.kind == last_kind_) return false;
    last_sequence_ = m.sequence;
    last_kind_ = m.kind;
    return true;
  }

 private:
  std::int64_t last_sequence_ = -1;
  std::int8_t last_kind_ = -1;
};

}  // namespace vine::bus
