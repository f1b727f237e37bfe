// `vine export LOG --mcap OUT.mcap`: a Vine LCM log as MCAP for Foxglove: its options; the
// work is vine::tools' (tools/include/vine/tools/export_mcap.hpp).
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/export_mcap.hpp"

namespace vine::cli {

void addExportCommands(CLI::App& app) {
  auto o = std::make_shared<tools::ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", "A log as MCAP for Foxglove: images, feature, 3-D shape, every field plottable");
  cmd->add_option("log", o->log_path, "LCM log")->required();
  cmd->add_option("--mcap", o->mcap_path, "MCAP file to write")->required();
  cmd->add_option("--robot", o->robot_path, "Robot YAML of the model (the tip frames and backbone)")->capture_default_str();
  cmd->add_option("--camera", o->camera_path, "Camera YAML (s* = its principal point on the image)")->capture_default_str();
  cmd->add_flag("--no-model", o->no_model, "No model shapes and no /tf (only the log's own messages)");
  cmd->add_flag("--accept-truncated", o->accept_truncated,
                "A truncated or corrupt log: export the events before the defect (warning, not exit 2)");
  cmd->callback([o] { tools::exportMcap(*o); });
}

}  // namespace vine::cli
