#pragma once
// `vine kinematics workspace`: the sweep written as CSV or PLY, and the Fig. 8 picture.
#include <string>

#include "vine/workspace.hpp"

namespace vine::cli {

struct WorkspaceCommandOptions {
  std::string robot_path;
  std::string output_path;  // .csv or .ply
  std::string plot_path;    // optional .png
  WorkspaceSweepOptions sweep;
  bool progress = false;
};

void runWorkspaceCommand(const WorkspaceCommandOptions& options);

}  // namespace vine::cli
