#include "vine/tools/command_outcome.hpp"

#include <iostream>

namespace vine::tools {

void checkLogDefect(const std::string& command, const std::string& path, const std::optional<bus::LogDefect>& defect,
                    std::int64_t events_before, bool accept) {
  if (!defect) return;
  if (defect->truncated_tail) {  // the writer stopped mid-event: everything before it is whole
    std::cerr << command << ": warning: " << bus::describeDefect(path, *defect) << " (the writer stopped mid-event; the "
              << events_before << " events before it used)" << std::endl;
    return;
  }
  std::cerr << command << ": " << (accept ? "warning: " : "error: ") << bus::describeDefect(path, *defect)
            << " (corruption inside the log; " << events_before << " events before it"
            << (accept ? " used)" : "; --accept-truncated uses them)") << std::endl;
  if (!accept) throw BadInputReported();
}

}  // namespace vine::tools
