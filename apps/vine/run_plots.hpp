#pragma once
// Plots of a run from its messages (a lockstep run's record or an LCM log): angular and
// pixel error against time, commanded and measured pressures, and the true tip path.
#include <string>
#include <vector>

#include "vine/nodes/lockstep_system.hpp"

namespace vine::cli {

/// Writes angular_error.png, pressures.png and (with ground truth) tip_path.png into `dir`;
/// returns the files written.
std::vector<std::string> writeRunPlots(const std::vector<nodes::RecordedMessage>& messages, const std::string& dir);

}  // namespace vine::cli
