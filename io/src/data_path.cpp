#include "vine/io/data_path.hpp"

#include <filesystem>
#include <system_error>

namespace vine::io {

namespace fs = std::filesystem;

std::vector<std::string> dataDirectories() {
  std::vector<std::string> dirs;
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (!error) dirs.push_back((self.parent_path().parent_path() / "share" / "vine").string());
  dirs.push_back(VINE_IO_SOURCE_DIR);
  return dirs;
}

std::string resolveDataPath(const std::string& path) {
  std::error_code error;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path, error)) return path;
  for (const std::string& dir : dataDirectories()) {
    const fs::path candidate = fs::path(dir) / path;
    if (fs::exists(candidate, error)) return candidate.string();
  }
  return path;
}

}  // namespace vine::io
