#pragma once
// The Python side of the vine tool (python/vine_tools: MCAP export, figures), run with the
// interpreter of the project's virtual environment.
//
// Where things are, for a tool in the build tree (build/bin/vine) and for an installed one
// (PREFIX/bin/vine, `cmake --install`):
//   interpreter   $VINE_PYTHON, else the .venv's python that CMake was configured with
//   vine_tools    build tree: SOURCE/python; installed: PREFIX/lib/vine/python
//   vine_lcm      build tree: build/lcmtypes/python; installed: PREFIX/lib/vine/python
#include <string>
#include <vector>

namespace vine::plot {

/// This executable's absolute path (/proc/self/exe).
std::string selfExecutable();

/// Runs `python -m module args...` with vine_tools and vine_lcm on its path, stdout and stderr
/// passed through; returns its exit status (128 + signal if it was killed). Throws
/// std::runtime_error if the interpreter cannot be started.
int runPythonModule(const std::string& module, const std::vector<std::string>& args);

}  // namespace vine::plot
