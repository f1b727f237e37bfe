// The strict LCM log reader (bus/lcm_log.hpp) on any file: every event up to the first
// defect, which is reported at an offset inside the file. Seeds: the heads of the recorded
// logs (vine_fuzz_seeds --log-heads) and the hand-made defects in corpus/lcm_log.
#include "fuzz_target.hpp"
#include "vine/bus/lcm_log.hpp"
#include "vine/demand.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const vine::fuzz::InputFile file(data, size, ".lcmlog");
  try {
    vine::bus::LcmLogReader reader(file.path());
    vine::bus::LogEvent event;
    std::uint64_t last_offset = 0;
    bool first = true;
    // Camera frames are skipped unread, as vine plot does; everything else is read.
    while (reader.next(event, [](const std::string& channel) { return channel != "VINE_CAMERA"; })) {
      if (event.offset >= size || (!first && event.offset <= last_offset)) __builtin_trap();
      last_offset = event.offset;
      first = false;
    }
    if (reader.defect() && reader.defect()->offset > size) __builtin_trap();
    if (reader.defect()) static_cast<void>(vine::bus::describeDefect(file.path(), *reader.defect()));
  } catch (const vine::InvalidInput&) {
  }
  return 0;
}
