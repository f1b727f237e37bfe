#include "vine/plot/python_tools.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

extern char** environ;

namespace vine::plot {
namespace {

namespace fs = std::filesystem;

struct PythonLayout {
  std::string interpreter;
  std::string path;  // PYTHONPATH entries (vine_tools, vine_lcm)
};

PythonLayout pythonLayout() {
  const fs::path bin = fs::path(selfExecutable()).parent_path();
  const fs::path installed = bin.parent_path() / "lib" / "vine" / "python";
  PythonLayout layout;
  const char* env = std::getenv("VINE_PYTHON");
  layout.interpreter = env && *env ? env : VINE_PYTHON_INTERPRETER;
  if (fs::exists(installed / "vine_tools" / "__init__.py")) {
    layout.path = installed.string();
  } else {
    layout.path = std::string(VINE_PYTHON_SOURCE_DIR) + ":" + VINE_LCM_PYTHON_DIR;
  }
  return layout;
}

}  // namespace

std::string selfExecutable() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) throw std::runtime_error("cannot read /proc/self/exe: " + error.message());
  return self.string();
}

int runPythonModule(const std::string& module, const std::vector<std::string>& args) {
  const PythonLayout layout = pythonLayout();
  std::vector<std::string> argv_text = {layout.interpreter, "-m", module};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);

  const char* old_path = std::getenv("PYTHONPATH");
  std::vector<std::string> env_text = {"PYTHONPATH=" + layout.path + (old_path && *old_path ? std::string(":") + old_path : "")};
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "PYTHONPATH=", 11) != 0) env_text.emplace_back(*e);
  }
  std::vector<char*> envp;
  for (std::string& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);

  pid_t pid = 0;
  if (const int error = posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), envp.data())) {
    throw std::runtime_error("cannot start " + layout.interpreter + ": " + std::strerror(error) +
                             " (run ./scripts/setup.sh, or set VINE_PYTHON)");
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace vine::plot
