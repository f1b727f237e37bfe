#pragma once
// How the work of a `vine` command ends when it does not simply return: the two outcomes the
// CLI maps to exit statuses (apps/vine/main.cpp: 1 and 2), and the one policy for a defect in
// an LCM log that every log-reading command shares.
#include <cstdint>
#include <optional>
#include <string>

#include "vine/bus/lcm_log.hpp"

namespace vine::tools {

/// The run completed but its result is a failure, and the work has printed why (exit 1).
struct CheckFailed {};

/// Bad input whose message the work has printed itself (exit 2).
struct BadInputReported {};

/// After reading a log: nothing if it had no defect; a truncated last event (the writer stopped
/// mid-event) is a warning; any other defect (corruption inside the file) is one line on stderr
/// naming the file and the byte offset, then BadInputReported, or with `accept` only a warning.
void checkLogDefect(const std::string& command, const std::string& path, const std::optional<bus::LogDefect>& defect,
                    std::int64_t events_before, bool accept);

}  // namespace vine::tools
