// `vine plot LOG --out DIR`: the run's plots from an LCM log; `vine plot LOG --csv CHANNEL
// --output FILE`: one channel as CSV: the options; the work is vine::tools'
// (tools/include/vine/tools/plot_log.hpp).
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/plot_log.hpp"

namespace vine::cli {

void addPlotCommands(CLI::App& app) {
  auto o = std::make_shared<tools::PlotOptions>();
  CLI::App* plot = app.add_subcommand("plot", "PNG plots of a run from its LCM log, or one channel as CSV");
  plot->add_option("log", o->log_path, "LCM log")->required();
  plot->add_option("--out", o->out_dir, "Folder for the PNG plots");
  plot->add_option("--camera", o->camera_path, "Camera YAML (the camera view: its size without a frame, the principal point as the target s*)")->capture_default_str();
  plot->add_option("--csv", o->csv_channel, "Export this channel as CSV (every field a column) instead of plotting");
  plot->add_option("--output", o->output_path, "CSV file (with --csv)");
  plot->add_flag("--accept-truncated", o->accept_truncated,
                 "A log corrupt inside: use the events before the defect (warning, not exit 2). A truncated last event "
                 "(the logger stopped mid-event) is always only a warning");
  plot->callback([o] { printJson(tools::runPlot(*o)); });
}

}  // namespace vine::cli
