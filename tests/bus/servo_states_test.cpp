// The servo's states on the bus: the controller's by value, searching and paused the node's,
// one name each (what `vine evaluate`'s final_servo_state and the displays print).
#include <gtest/gtest.h>

#include "vine/bus/servo_states.hpp"

namespace vine::bus {
namespace {

TEST(ServoStates, TheBusStateIsTheControllersOrSearching) {
  EXPECT_EQ(servoStatusState(ServoState::kServoing, false), ServoStatusMessage::STATE_SERVOING);
  EXPECT_EQ(servoStatusState(ServoState::kTargetLost, true), ServoStatusMessage::STATE_SEARCHING);
  EXPECT_STREQ(servoStatusStateName(ServoStatusMessage::STATE_CALIBRATION_FAILED), "calibration failed");
  EXPECT_STREQ(servoStatusStateName(ServoStatusMessage::STATE_TARGET_LOST), "target lost");
  EXPECT_STREQ(servoStatusStateName(ServoStatusMessage::STATE_SEARCHING), "searching");
  EXPECT_STREQ(servoStatusStateName(ServoStatusMessage::STATE_PAUSED), "paused");
  EXPECT_STREQ(servoStatusStateName(-1), "unknown");
  EXPECT_STREQ(servoStatusStateName(42), "unknown");
}

}  // namespace
}  // namespace vine::bus
