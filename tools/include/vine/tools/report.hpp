#pragma once
// `vine report`: the paper's experiments on the simulator (the true robot with gravity and tip
// mass, so the controller's model is wrong as on a real robot), one page beside the paper's
// numbers: DIR/report.md with PNG figures and DIR/report.json with every number.
// docs/report.md describes every section.
#include <set>
#include <string>
#include <vector>

namespace vine::tools {

struct ReportOptions {
  std::string out_dir = "out/report";
  std::string only;  // comma-separated sections; empty: all
  std::string config_dir = "config";
  std::string servo_config_path = "config/servo.yaml";
  bool quick = false;     // fewer samples, coarser simulation ticks (for tests)
  bool progress = false;  // a progress bar on stderr
};

/// The sections, in the page's order.
const std::vector<std::string>& reportSections();

/// "workspace,step" -> the sections named; empty -> all. Throws vine::InvalidInput naming
/// --only and listing the sections.
std::set<std::string> parseReportSections(const std::string& only);

struct ReportFiles {
  std::string markdown, json;
};

/// Reads and checks every input, then runs the selected sections and writes the page, its
/// figures and its JSON into options.out_dir. Throws vine::InvalidInput for bad input (before
/// anything is written).
ReportFiles writeReport(const ReportOptions& options);

}  // namespace vine::tools
