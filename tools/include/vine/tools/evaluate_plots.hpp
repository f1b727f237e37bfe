#pragma once
// The plots of `vine evaluate` (on the project's plot library, plot/):
//   success_vs_factors.png  the share of runs with every target reached, per bin of each
//                           drawn factor that varies in the sweep (run counts on the bars)
//   failures_by_cause.png   failed runs per named cause
//   reach_histograms.png    time to reach each reached target, closest approach of every target
#include <string>
#include <vector>

#include "vine/experiments/evaluate.hpp"

namespace vine::tools {

/// Writes the plots into `dir`; returns their paths.
std::vector<std::string> writeEvaluatePlots(const std::vector<experiments::RunResult>& results, const std::string& dir);

}  // namespace vine::tools
