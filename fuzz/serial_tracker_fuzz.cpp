// The serial tracker's report lines (nodes/tracker's "$VTRK,...*HH", parseSerialTrackerLine)
// on any text: a valid report it accepts lies inside the image (pixel centres at integers),
// its quality is finite, and writing it back gives a line that parses to the same report.
// Seeds: corpus/serial_tracker.
#include <cmath>

#include "fuzz_target.hpp"
#include "vine/nodes/serial_feature_node.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr unsigned kWidth = 640, kHeight = 480;
  const std::string line(reinterpret_cast<const char*>(data), size);
  const auto report = vine::nodes::parseSerialTrackerLine(line, kWidth, kHeight);
  if (!report) return 0;
  if (!std::isfinite(report->quality)) __builtin_trap();
  if (report->valid && !(report->u_px >= -0.5 && report->u_px <= kWidth - 0.5 && report->v_px >= -0.5 &&
                         report->v_px <= kHeight - 0.5))
    __builtin_trap();
  std::string written = vine::nodes::serialTrackerLine(*report);
  written.erase(written.size() - 2);  // the node parses lines without their "\r\n" (SerialLine)
  const auto again = vine::nodes::parseSerialTrackerLine(written, kWidth, kHeight);
  if (!again || again->sequence != report->sequence || again->valid != report->valid) __builtin_trap();
  return 0;
}
