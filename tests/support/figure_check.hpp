#pragma once
// Checks figures as a reader would (vine_tools.figures --check, python/vine_tools/figures.py:
// a title, units on both axes, titles that fit once drawn), run with the project's .venv.
#include <string>
#include <vector>

#include "support/run_command.hpp"

namespace vine::testing {

/// The problems found in the data files (FIGURE.json) beside these PNGs, one a line in `out`;
/// exit status 0 when there are none.
inline CommandResult checkFigures(const std::string& source_dir, const std::vector<std::string>& png_paths) {
  std::string command = "PYTHONPATH=" + source_dir + "/python " + source_dir + "/.venv/bin/python -m vine_tools.figures --check";
  for (const std::string& png : png_paths) command += " '" + png.substr(0, png.size() - 4) + ".json'";
  return runCommand(command);
}

}  // namespace vine::testing
