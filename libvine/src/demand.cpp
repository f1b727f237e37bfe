#include "vine/demand.hpp"

#include <cstdio>
#include <cstdlib>

namespace vine::internal {

void demandFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "vine: internal invariant violated: %s (%s:%d)\n", condition, file, line);
  std::abort();
}

}  // namespace vine::internal
