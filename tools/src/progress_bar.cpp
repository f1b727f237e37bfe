#include "vine/tools/progress_bar.hpp"

#include <unistd.h>

#include <cstdio>

namespace vine::tools {

ProgressBar::ProgressBar(std::uint64_t total, bool enabled)
    : total_(total), enabled_(enabled && total > 0) {}

void ProgressBar::update(std::uint64_t done, const std::string& note) {
  if (!enabled_) return;
  const int percent = static_cast<int>(100 * done / total_);
  if (percent == last_percent_ && note == last_note_) return;
  const std::size_t erase = last_note_.size() > note.size() ? last_note_.size() - note.size() : 0;
  last_percent_ = percent;
  last_note_ = note;
  const int filled = percent / 4;
  std::fprintf(stderr, "\r[%.*s%*s] %3d%%%s%s%*s", filled, "#########################", 25 - filled, "", percent,
               note.empty() ? "" : "  ", note.c_str(), static_cast<int>(erase), "");
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (enabled_) std::fprintf(stderr, "\n");
}

bool stderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

}  // namespace vine::tools
