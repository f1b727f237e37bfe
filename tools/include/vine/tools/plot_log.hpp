#pragma once
// The work of `vine plot` (apps/vine/plot_command.cpp holds its options): a run's plots from
// its LCM log (run_plots.hpp, the code path of `vine demo`), or every field of every message
// on one channel as CSV columns (arrays flattened with indices; the type is found from the
// messages' LCM fingerprint, so any Vine channel works). A log corrupt inside is refused
// (tools::checkLogDefect) before anything is written.
#include <nlohmann/json.hpp>
#include <string>

namespace vine::tools {

struct PlotOptions {
  std::string log_path;
  std::string out_dir;  // the plots; or, with csv_channel, nothing
  std::string camera_path = "config/cameras/tip_fisheye_170.yaml";
  std::string csv_channel;
  std::string output_path;  // the CSV, with csv_channel
  bool accept_truncated = false;
};

/// Writes the plots (or the channel's CSV); returns the JSON the command prints.
nlohmann::json runPlot(const PlotOptions& options);

}  // namespace vine::tools
