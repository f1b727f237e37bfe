#pragma once
// The progress bar the long commands (`vine report`, `vine kinematics workspace`, `vine
// evaluate`) draw on stderr.
#include <cstdint>
#include <string>

namespace vine::tools {

/// Progress on stderr ("\r[#####     ] 52%"), only when stderr is a terminal unless forced;
/// `note` (e.g. the time left) follows the percentage and redraws the line when it changes.
class ProgressBar {
 public:
  ProgressBar(std::uint64_t total, bool enabled);
  void update(std::uint64_t done, const std::string& note = "");
  void finish();

 private:
  std::uint64_t total_;
  bool enabled_;
  int last_percent_ = -1;
  std::string last_note_;
};

bool stderrIsTerminal();

}  // namespace vine::tools
