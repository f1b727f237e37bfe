#pragma once
// Settling time of a sampled error (the step responses of Fig. 17): shared by the servo's
// closed-loop tests and vine::experiments (`vine report`).
#include <vector>

namespace vine {

/// The time from which `values` stay below `threshold` to the end: the sample after the last
/// one at or above it (NaN counts as above); t_s.front() if every value is below; +infinity
/// if there are none or the last is not below. t_s and values have equal lengths.
double settlingTime(const std::vector<double>& t_s, const std::vector<double>& values, double threshold);

}  // namespace vine
