// `vine report`: the options; the work is vine::tools::writeReport (tools/report.hpp).
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/report.hpp"

namespace vine::cli {

void addReportCommands(CLI::App& app) {
  auto o = std::make_shared<tools::ReportOptions>();
  CLI::App* cmd = app.add_subcommand("report", "Runs the paper's experiments in the simulator and writes report.md (with "
                                               "PNG figures) and report.json beside the paper's numbers");
  cmd->add_option("--out", o->out_dir, "Output folder")->capture_default_str();
  cmd->add_option("--only", o->only, "Comma-separated sections: workspace, jacobian, curvature, bode, step, light, "
                                     "obstacle, calibration, spin, laws (default: all)");
  cmd->add_flag("--quick", o->quick, "Fewer samples, coarser simulation ticks (for tests)");
  cmd->add_option("--config-dir", o->config_dir, "Folder with robot.yaml, robots/ and scenarios/")->capture_default_str();
  cmd->add_option("--servo-config", o->servo_config_path, "Servo YAML (the laws compared start from it)")->capture_default_str();
  cmd->add_flag("--progress,!--no-progress", o->progress, "Progress bar on stderr (default: when stderr is a terminal)");
  o->progress = stderrIsTerminal();
  cmd->callback([o] {
    const tools::ReportFiles files = tools::writeReport(*o);
    printJson({{"report", files.markdown}, {"json", files.json}});
  });
}

}  // namespace vine::cli
