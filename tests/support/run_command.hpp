#pragma once
// Runs a shell command for CLI tests and captures its exit status, stdout and stderr.
#include <string>

namespace vine::testing {

struct CommandResult {
  int exit_status = -1;
  std::string out;
  std::string err;
};

/// Runs `command` with /bin/sh; stdout and stderr are captured through temporary files.
CommandResult runCommand(const std::string& command);

/// A fresh, empty temporary directory (removed by the OS tmp cleaner, not by the test).
std::string makeTemporaryDirectory(const std::string& name);

std::string readFile(const std::string& path);
void writeFile(const std::string& path, const std::string& text);
bool fileExists(const std::string& path);

}  // namespace vine::testing
