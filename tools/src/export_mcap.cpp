#include "vine/tools/export_mcap.hpp"

#include <filesystem>
#include <vector>

#include "vine/demand.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/plot/python_tools.hpp"
#include "vine/tools/command_outcome.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::tools {
namespace {

constexpr int kPythonBadInput = 2;  // vine_tools' exit status for bad input, as every Vine tool's

}  // namespace

void exportMcap(const ExportOptions& o) {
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
  if (status == kPythonBadInput) throw BadInputReported{};
  if (status != 0) throw CheckFailed{};
}

}  // namespace vine::tools
