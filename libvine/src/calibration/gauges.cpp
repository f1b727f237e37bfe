#include "internal.hpp"

#include <algorithm>

namespace vine::calibration_internal {
namespace {

const char* kStiffnessGauge =
    "gauge: scaling K, kappa and every k_i together changes no tip position; K is held at the "
    "initial value, so the fitted stiffnesses are relative to it";
const char* kAngleGauge =
    "gauge: a common offset of every psi_i is traded exactly against the registration's "
    "rotation about base z; psi_1 is held at the initial value";

}  // namespace

std::vector<HeldSlot> heldSlots(const CalibrationOptions& o) {
  std::vector<HeldSlot> held;
  if (!o.fit_robot) {
    for (int k = 0; k < slot::kRobotEnd; ++k) held.push_back({k, "registration alone: robot held"});
  } else {
    held.push_back({slot::kAxialStiffness, kStiffnessGauge});
    if (!o.fit_angles) {
      for (int i = 0; i < kNumSpams; ++i) {
        held.push_back({slot::kAngle + i, "fix-angles: held at the initial value"});
      }
    } else if (o.register_tracker) {
      held.push_back({slot::kAngle, kAngleGauge});
    }
  }
  if (!o.register_tracker) {
    for (int a = 0; a < 6; ++a) {
      held.push_back({slot::kRotation + a, "base-frame: data already in the base frame"});
    }
  }
  return held;
}

std::vector<int> freeSlots(const std::vector<HeldSlot>& held) {
  std::vector<int> free;
  for (int k = 0; k < slot::kCount; ++k) {
    if (std::none_of(held.begin(), held.end(), [k](const HeldSlot& h) { return h.slot == k; })) {
      free.push_back(k);
    }
  }
  return free;
}

}  // namespace vine::calibration_internal
