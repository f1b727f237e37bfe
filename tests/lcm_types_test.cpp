// The lcmtypes pipeline: generated C++ types encode and decode (the first real type).
#include <gtest/gtest.h>

#include <vector>

#include "vine_lcm/pressure_command_t.hpp"

namespace {

TEST(LcmTypes, PressureCommandRoundTrips) {
  vine_lcm::pressure_command_t command;
  command.utime = 1234567;
  command.sequence = 42;
  command.answered_frame_utime = 1200000;
  command.spam_pressure_kpa[0] = 1.5;
  command.spam_pressure_kpa[1] = 0.0;
  command.spam_pressure_kpa[2] = 13.8;
  command.main_tube_pressure_kpa = 10.0;
  std::vector<uint8_t> buffer(command.getEncodedSize());
  ASSERT_EQ(command.encode(buffer.data(), 0, static_cast<int>(buffer.size())),
            static_cast<int>(buffer.size()));
  vine_lcm::pressure_command_t decoded;
  ASSERT_EQ(decoded.decode(buffer.data(), 0, static_cast<int>(buffer.size())),
            static_cast<int>(buffer.size()));
  EXPECT_EQ(decoded.utime, 1234567);
  EXPECT_EQ(decoded.sequence, 42);
  EXPECT_EQ(decoded.spam_pressure_kpa[2], 13.8);
  // A truncated buffer is refused, not read past its end.
  EXPECT_LT(decoded.decode(buffer.data(), 0, static_cast<int>(buffer.size()) - 1), 0);
}

}  // namespace
