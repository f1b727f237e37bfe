// `vine export LOG --mcap OUT.mcap`: a Vine LCM log as MCAP for Foxglove. The format is
// written by foxglove-sdk in python/vine_tools/mcap_export.py (topics: foxglove_topics.py);
// this command finds the model and camera files, checks the arguments and runs it, with
// itself as the model's kinematics (`vine kinematics fk --input -`, the same libvine model).
#include <filesystem>
#include <memory>

#include "cli_support.hpp"
#include "vine/plot/python_tools.hpp"
#include "vine/demand.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/robot_yaml.hpp"

namespace vine::cli {
namespace {

struct ExportOptions {
  std::string log_path;
  std::string mcap_path;
  std::string robot_path = "config/robot.yaml";
  std::string camera_path = "config/cameras/tip_fisheye_170.yaml";
  bool no_model = false;
  bool accept_truncated = false;
};

void runExport(const ExportOptions& o) {
  if (!std::filesystem::is_regular_file(o.log_path)) throw InvalidInput(o.log_path + ": cannot open (no such file)");
  const KannalaBrandtCamera camera = visp::loadCameraYaml(o.camera_path);
  std::string desired_px;
  io::appendNumber(desired_px, camera.u0);
  desired_px += ',';
  io::appendNumber(desired_px, camera.v0);
  std::vector<std::string> args = {o.log_path, "--mcap", o.mcap_path, "--desired-px", desired_px};
  if (!o.no_model) {
    io::loadRobotYaml(o.robot_path);  // bad robot file: exit 2 here, naming file and key
    args.insert(args.end(), {"--vine", plot::selfExecutable(), "--robot", o.robot_path});
  }
  if (o.accept_truncated) args.push_back("--accept-truncated");
  const int status = plot::runPythonModule("vine_tools.mcap_export", args);
  if (status == kExitBadInput) throw BadInputReported{};
  if (status != kExitOk) throw CheckFailed{};
}

}  // namespace

void addExportCommands(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", "A log as MCAP for Foxglove: images, feature, 3-D shape, every field plottable");
  cmd->add_option("log", o->log_path, "LCM log")->required();
  cmd->add_option("--mcap", o->mcap_path, "MCAP file to write")->required();
  cmd->add_option("--robot", o->robot_path, "Robot YAML of the model (the tip frames and backbone)")->capture_default_str();
  cmd->add_option("--camera", o->camera_path, "Camera YAML (s* = its principal point on the image)")->capture_default_str();
  cmd->add_flag("--no-model", o->no_model, "No model shapes and no /tf (only the log's own messages)");
  cmd->add_flag("--accept-truncated", o->accept_truncated,
                "A truncated or corrupt log: export the events before the defect (warning, not exit 2)");
  cmd->callback([o] { runExport(*o); });
}

}  // namespace vine::cli
