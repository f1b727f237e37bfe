#pragma once
// A strict reader of LCM event logs (the format lcm-logger writes and lcm::LogFile reads):
// per event, big-endian: sync word 0xEDA1DA01, event number (int64), timestamp [us] (int64),
// channel length (int32), data length (int32), the channel name, the data.
//
// Why not lcm::LogFile: on a bad sync word it silently scans forward to the next one, so a
// corrupt log would replay with events missing and nobody told. This reader stops at the
// first defect (bad sync word, implausible lengths, a truncated event) and reports its byte
// offset; every event before it has been delivered. Events whose channel the caller does
// not want are skipped without reading their data (camera frames).
//
// Two kinds of defect: a truncated LAST event (a whole header or a plausible one whose bytes
// run past the end of the file: the writer stopped mid-event, as a killed lcm-logger leaves
// it) is LogDefect::truncated_tail, which callers accept with a warning; anything else (a bad
// sync word, implausible lengths) is corruption inside the file, which they refuse. A
// corrupted length that still looks plausible and points past the end cannot be told from a
// truncation: it is reported as one.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace vine::bus {

struct LogEvent {
  std::int64_t event_number = 0;
  std::int64_t utime = 0;           // the logger's receive time [us]
  std::string channel;
  std::vector<std::uint8_t> data;   // empty when the channel was skipped
  std::uint64_t offset = 0;         // byte offset of the event's sync word
};

struct LogDefect {
  std::uint64_t offset = 0;         // where the bad event starts
  std::string what;                 // "bad sync word", "truncated last event", ...
  bool truncated_tail = false;      // only the last event is cut short (the writer stopped mid-event)
};

class LcmLogReader {
 public:
  static constexpr std::uint32_t kSyncWord = 0xEDA1DA01;
  static constexpr std::int32_t kMaxChannelLength = 255;
  static constexpr std::int32_t kMaxDataLength = 64 << 20;  // above camera_image_t's maximum

  /// Opens the log; throws vine::InvalidInput naming the file if it cannot be read.
  explicit LcmLogReader(const std::string& path);
  ~LcmLogReader();
  LcmLogReader(const LcmLogReader&) = delete;
  LcmLogReader& operator=(const LcmLogReader&) = delete;

  /// The next event (its data read only if `want(channel)`); false at the end of the log or
  /// at the first defect (then defect() says where).
  bool next(LogEvent& event, const std::function<bool(const std::string&)>& want = {});
  const std::optional<LogDefect>& defect() const { return defect_; }
  std::uint64_t offset() const { return offset_; }
  const std::string& path() const { return path_; }

 private:
  bool fail(std::uint64_t at, const std::string& what, bool truncated_tail = false);
  bool readExactly(void* out, std::size_t size);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0;
  std::uint64_t offset_ = 0;
  std::optional<LogDefect> defect_;
};

/// "FILE: byte N: what" for messages.
std::string describeDefect(const std::string& path, const LogDefect& defect);

}  // namespace vine::bus
