#pragma once
// Mean and median of a sample (sweep summaries, calibration figures, camera checks): the one
// definition, so that every report's "median" means the same.
#include <algorithm>
#include <numeric>
#include <vector>

namespace vine {

/// The arithmetic mean; 0 for an empty sample.
inline double meanOf(const std::vector<double>& values) {
  return values.empty() ? 0.0 : std::accumulate(values.begin(), values.end(), 0.0) / values.size();
}

/// The middle value (the mean of the two middle ones for an even count); 0 for an empty sample.
inline double medianOf(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2) return *middle;
  return 0.5 * (*middle + *std::max_element(values.begin(), middle));
}

}  // namespace vine
