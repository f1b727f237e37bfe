#pragma once
// The work of `vine export LOG --mcap OUT.mcap` (apps/vine/export_command.cpp holds its
// options): a Vine LCM log as MCAP for Foxglove. The format is written by foxglove-sdk in
// python/vine_tools/mcap_export.py (topics: foxglove_topics.py); this finds the model and
// camera files, checks them and runs it, with this executable as the model's kinematics
// (`vine kinematics fk --input -`, the same libvine model).
#include <string>

namespace vine::tools {

struct ExportOptions {
  std::string log_path;
  std::string mcap_path;
  std::string robot_path = "config/robot.yaml";
  std::string camera_path = "config/cameras/tip_fisheye_170.yaml";
  bool no_model = false;
  bool accept_truncated = false;
};

/// Writes the MCAP file. Bad files throw vine::InvalidInput naming them before the export
/// starts; the exporter's own bad-input verdict throws tools::BadInputReported and any other
/// failure tools::CheckFailed (it has printed why).
void exportMcap(const ExportOptions& options);

}  // namespace vine::tools
