#pragma once
// `vine kinematics workspace`: the sweep written as CSV or PLY, and the Fig. 8 picture.
#include <string>

#include "vine/workspace.hpp"

namespace vine::tools {

struct WorkspaceCommandOptions {
  std::string robot_path;
  std::string output_path;  // .csv or .ply
  std::string plot_path;    // optional .png
  WorkspaceSweepOptions sweep;
  bool progress = false;
};

void runWorkspaceCommand(const WorkspaceCommandOptions& options);

/// The four panels of Fig. 8 (steering surface at sweep.alpha, or alpha_max when the sweep
/// is not at a fixed alpha, and the workspace with growth) from at most 400000 samples each.
void writeWorkspaceFigure(const KinematicsModel& model, const WorkspaceSweepOptions& sweep, const std::string& png_path);

}  // namespace vine::tools
