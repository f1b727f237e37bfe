#pragma once
// What every fuzz target here shares (docs/fuzzing.md).
//
// Each target defines LLVMFuzzerTestOneInput. Built by scripts/fuzz.sh with clang's
// -fsanitize=fuzzer,address,undefined it is a libFuzzer binary; built in the ordinary build
// it links standalone_main.cpp instead and replays files (the seed corpora, in ctest).
//
// The oracle: a parser given any bytes either succeeds or throws vine::InvalidInput (the
// project's "clear error"); any other exception, a crash, a leak or undefined behaviour is a
// finding. Targets therefore catch vine::InvalidInput only.
#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace vine::fuzz {

/// A file holding exactly `data`, for loaders that take a path: `input<extension>` in a
/// private directory made once per process (under $TMPDIR, else /tmp), removed on
/// destruction. The extension matters to loaders that dispatch on it (.yaml against .xml).
class InputFile {
 public:
  InputFile(const std::uint8_t* data, std::size_t size, const std::string& extension);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace vine::fuzz
