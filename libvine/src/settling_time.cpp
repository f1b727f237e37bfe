#include "vine/settling_time.hpp"

#include <limits>

#include "vine/demand.hpp"

namespace vine {

double settlingTime(const std::vector<double>& t_s, const std::vector<double>& values, double threshold) {
  VINE_DEMAND(t_s.size() == values.size());
  if (values.empty() || !(values.back() < threshold)) return std::numeric_limits<double>::infinity();
  for (std::size_t k = values.size(); k-- > 0;) {
    if (!(values[k] < threshold)) return t_s[k + 1];
  }
  return t_s.front();
}

}  // namespace vine
