#pragma once
// Where the tools find their data files (config/robot.yaml, config/scenarios/..., data/...)
// when run from another folder: a relative path is tried, in order,
//   1. as given (the working directory),
//   2. beside the installed tool: <tool's folder>/../share/vine/<path> (`cmake --install`),
//   3. in the source tree the tool was built from (a tool in build/bin).
// Absolute paths are used as given.
#include <string>
#include <vector>

namespace vine::io {

/// The first existing candidate, else `path` unchanged (the open then fails naming it).
std::string resolveDataPath(const std::string& path);

/// The folders tried after the working directory (for messages and docs).
std::vector<std::string> dataDirectories();

}  // namespace vine::io
