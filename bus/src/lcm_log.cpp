#include "vine/bus/lcm_log.hpp"

#include <sys/stat.h>

#include "vine/demand.hpp"

namespace vine::bus {
namespace {

std::uint64_t bigEndian(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

constexpr std::size_t kHeaderBytes = 4 + 8 + 8 + 4 + 4;

}  // namespace

LcmLogReader::LcmLogReader(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "rb")) {
  struct stat info {};
  if (!file_ || ::stat(path.c_str(), &info) != 0 || !S_ISREG(info.st_mode)) {
    if (file_) std::fclose(file_);
    throw InvalidInput(path + ": cannot read the LCM log");
  }
  size_ = static_cast<std::uint64_t>(info.st_size);
}

LcmLogReader::~LcmLogReader() { std::fclose(file_); }

bool LcmLogReader::fail(std::uint64_t at, const std::string& what, bool truncated_tail) {
  defect_ = LogDefect{at, what, truncated_tail};
  return false;
}

bool LcmLogReader::readExactly(void* out, std::size_t size) {
  if (size == 0) return true;
  if (std::fread(out, 1, size, file_) != size) return false;
  offset_ += size;
  return true;
}

bool LcmLogReader::next(LogEvent& event, const std::function<bool(const std::string&)>& want) {
  if (defect_ || offset_ == size_) return false;
  const std::uint64_t start = offset_;
  std::uint8_t header[kHeaderBytes];
  const std::uint64_t left = size_ - offset_;
  if (left < kHeaderBytes) {  // the end of the file inside a header: a cut tail, if it starts like one
    std::uint8_t sync[4];
    if (left >= 4 && (!readExactly(sync, 4) || bigEndian(sync, 4) != kSyncWord)) {
      return fail(start, "bad sync word (not an LCM log, or corrupt)");
    }
    return fail(start, "truncated last event (header: " + std::to_string(left) + " of " + std::to_string(kHeaderBytes) +
                           " bytes)", /*truncated_tail=*/true);
  }
  if (!readExactly(header, kHeaderBytes)) return fail(start, "read error in an event header");
  if (bigEndian(header, 4) != kSyncWord) return fail(start, "bad sync word (not an LCM log, or corrupt)");
  const auto channel_length = static_cast<std::int32_t>(bigEndian(header + 20, 4));
  const auto data_length = static_cast<std::int32_t>(bigEndian(header + 24, 4));
  if (channel_length <= 0 || channel_length > kMaxChannelLength) {
    return fail(start, "implausible channel name length " + std::to_string(channel_length));
  }
  if (data_length < 0 || data_length > kMaxDataLength) {
    return fail(start, "implausible data length " + std::to_string(data_length));
  }
  if (offset_ + static_cast<std::uint64_t>(channel_length) + static_cast<std::uint64_t>(data_length) > size_) {
    return fail(start, "truncated last event (" + std::to_string(channel_length + data_length) + " bytes announced, " +
                           std::to_string(size_ - offset_) + " left)", /*truncated_tail=*/true);
  }
  event.offset = start;
  event.event_number = static_cast<std::int64_t>(bigEndian(header + 4, 8));
  event.utime = static_cast<std::int64_t>(bigEndian(header + 12, 8));
  event.channel.resize(static_cast<std::size_t>(channel_length));
  if (!readExactly(event.channel.data(), event.channel.size())) return fail(start, "truncated channel name");
  if (!want || want(event.channel)) {
    event.data.resize(static_cast<std::size_t>(data_length));
    if (!readExactly(event.data.data(), event.data.size())) return fail(start, "truncated event data");
  } else {
    event.data.clear();
    if (std::fseek(file_, data_length, SEEK_CUR) != 0) return fail(start, "truncated event data");
    offset_ += static_cast<std::uint64_t>(data_length);
  }
  return true;
}

std::string describeDefect(const std::string& path, const LogDefect& defect) {
  return path + ": byte " + std::to_string(defect.offset) + ": " + defect.what;
}

}  // namespace vine::bus
