#pragma once
// The servo's state on VINE_SERVO_STATUS (servo_status_t STATE_*): the controller's
// ServoState by value, and two states only the node has (paused by the operator; searching,
// which the controller counts as target lost). One name for each, wherever it is printed.
#include <cstdint>

#include "vine/servo/servo_controller.hpp"
#include "vine_lcm/servo_status_t.hpp"

namespace vine::bus {

using ServoStatusMessage = vine_lcm::servo_status_t;
using ServoState = servo::ServoState;

static_assert(static_cast<int>(ServoState::kIdle) == ServoStatusMessage::STATE_IDLE);
static_assert(static_cast<int>(ServoState::kCalibrating) == ServoStatusMessage::STATE_CALIBRATING);
static_assert(static_cast<int>(ServoState::kServoing) == ServoStatusMessage::STATE_SERVOING);
static_assert(static_cast<int>(ServoState::kAligned) == ServoStatusMessage::STATE_ALIGNED);
static_assert(static_cast<int>(ServoState::kHolding) == ServoStatusMessage::STATE_HOLDING);
static_assert(static_cast<int>(ServoState::kTargetLost) == ServoStatusMessage::STATE_TARGET_LOST);
static_assert(static_cast<int>(ServoState::kManual) == ServoStatusMessage::STATE_MANUAL);
static_assert(static_cast<int>(ServoState::kCalibrationFailed) == ServoStatusMessage::STATE_CALIBRATION_FAILED);

/// The bus's state for the controller's (searching: a target-lost controller returning to its
/// last steady set-point).
inline std::int8_t servoStatusState(ServoState state, bool searching) {
  return searching ? ServoStatusMessage::STATE_SEARCHING : static_cast<std::int8_t>(state);
}

/// A STATE_* value's name ("unknown" for a value no servo sends).
inline const char* servoStatusStateName(int state) {
  switch (state) {
    case ServoStatusMessage::STATE_PAUSED: return "paused";
    case ServoStatusMessage::STATE_SEARCHING: return "searching";
    case ServoStatusMessage::STATE_IDLE:
    case ServoStatusMessage::STATE_CALIBRATING:
    case ServoStatusMessage::STATE_SERVOING:
    case ServoStatusMessage::STATE_ALIGNED:
    case ServoStatusMessage::STATE_HOLDING:
    case ServoStatusMessage::STATE_TARGET_LOST:
    case ServoStatusMessage::STATE_MANUAL:
    case ServoStatusMessage::STATE_CALIBRATION_FAILED:
      return servo::servoStateName(static_cast<ServoState>(state));
    default: return "unknown";
  }
}

}  // namespace vine::bus
