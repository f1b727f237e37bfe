#pragma once
// The work of `vine evaluate` (apps/vine/evaluate_command.cpp holds its options;
// docs/evaluate.md): the closed loop on many generated robots and scenes (or the user's own
// scenario files), each run as its own `vine demo --lockstep` process on a pool of cores
// (the sweep's logic is vine::experiments' evaluate.hpp), with progress on stderr, then
// results.csv, summary.md and the plots.
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>

#include "vine/experiments/evaluate.hpp"

namespace vine::tools {

struct EvaluateOptions {
  experiments::SweepOptions sweep;
  int jobs = 0;  // 0: every core
  bool resume = false;
  bool list_jobs = false;
  bool collect = false;
};

/// Runs the sweep (or, with list_jobs, prints each run's command line to `job_lines` and runs
/// nothing). Returns the totals the command prints; nothing with list_jobs. A sweep stopped by
/// a signal keeps its finished runs and throws tools::CheckFailed; bad options throw
/// vine::InvalidInput.
std::optional<nlohmann::json> runEvaluate(EvaluateOptions options, std::ostream& job_lines);

}  // namespace vine::tools
