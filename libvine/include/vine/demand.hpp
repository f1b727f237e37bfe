#pragma once
// Always-on invariant checks (like DRAKE_DEMAND). A failed VINE_DEMAND is a bug in
// Vine, never bad user input: bad input is reported with vine::InvalidInput instead.
#include <stdexcept>
#include <string>

namespace vine {

/// Thrown for bad user input (robot file, CSV row, command-line value). The message
/// names what was wrong (file, line, key or field) so that it can be shown as is.
class InvalidInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
[[noreturn]] void demandFailed(const char* condition, const char* file, int line);
}  // namespace internal

}  // namespace vine

#define VINE_DEMAND(condition)                                      \
  do {                                                              \
    if (!(condition)) {                                             \
      ::vine::internal::demandFailed(#condition, __FILE__, __LINE__); \
    }                                                               \
  } while (false)
