#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <unistd.h>

#include "fuzz_target.hpp"

namespace vine::fuzz {
namespace {

const std::string& privateDirectory() {
  static const std::string directory = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/vine-fuzz-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("cannot make " + pattern);
    return pattern;
  }();
  return directory;
}

}  // namespace

InputFile::InputFile(const std::uint8_t* data, std::size_t size, const std::string& extension)
    : path_(privateDirectory() + "/input" + extension) {
  std::FILE* file = std::fopen(path_.c_str(), "wb");
  if (file == nullptr) throw std::runtime_error("cannot write " + path_);
  const bool written = size == 0 || std::fwrite(data, 1, size, file) == size;
  std::fclose(file);
  if (!written) throw std::runtime_error("cannot write " + path_);
}

InputFile::~InputFile() { std::remove(path_.c_str()); }

}  // namespace vine::fuzz
