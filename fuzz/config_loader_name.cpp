// Which loader this config_<loader> fuzz target runs (config_loader_fuzz.cpp's table).
namespace vine::fuzz {
const char* configLoaderName() { return VINE_FUZZ_LOADER; }
}  // namespace vine::fuzz
