// vine_fuzz_seeds: writes the seed corpora of the fuzz targets (scripts/fuzz.sh runs it
// before fuzzing). The seeds come from the repository itself, so they follow the code and
// the recorded data as they change: messages of every channel from the data/logs logs,
// those messages signed, heads and damaged copies of a log, and frames of both serial
// protocols made by their own encoders. The configuration targets take config/ directly.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_key.hpp"
#include "vb_protocol.h"
#include "vine/bus/lcm_log.hpp"
#include "vine/nodes/bno055.hpp"
#include "vine/nodes/serial_feature_node.hpp"
#include "vine/nodes/serial_valve_backend.hpp"

namespace fs = std::filesystem;

namespace {

using Bytes = std::vector<std::uint8_t>;

void writeSeed(const fs::path& directory, const std::string& name, const Bytes& bytes) {
  fs::create_directories(directory);
  std::ofstream(directory / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                          static_cast<std::streamsize>(bytes.size()));
}

/// Up to `per_channel` events of every channel (camera frames excepted: their size is not a
/// decoder's concern and would make every input megabytes).
std::map<std::string, std::vector<Bytes>> eventsByChannel(const std::string& log, int per_channel) {
  std::map<std::string, std::vector<Bytes>> events;
  vine::bus::LcmLogReader reader(log);
  vine::bus::LogEvent event;
  while (reader.next(event, [](const std::string& channel) { return channel != "VINE_CAMERA"; })) {
    std::vector<Bytes>& kept = events[event.channel];
    if (!event.data.empty() && static_cast<int>(kept.size()) < per_channel) kept.push_back(event.data);
  }
  return events;
}

void appendFramed(Bytes& out, const Bytes& message) {
  out.push_back(static_cast<std::uint8_t>(message.size() & 0xFF));
  out.push_back(static_cast<std::uint8_t>(message.size() >> 8));
  out.insert(out.end(), message.begin(), message.end());
}

/// Pressure commands signed as a sender on the fuzz key would sign them: one, a sequence of
/// three, and the same one twice (a replay), each framed for authenticated_bus_fuzz.
void writeSignedSeeds(const fs::path& out, const std::string& prefix, const std::vector<Bytes>& commands) {
  using namespace vine;
  const bus::BusKey key = bus::BusKey::fromBytes(fuzz::fuzzKeyBytes());
  bus::InMemoryBus wire;
  bus::AuthenticationOptions options;
  options.sender_id = fuzz::kSeedSenderId;
  bus::AuthenticatedBus sender(wire, key, [] { return fuzz::kSeedClockUtime; }, options);
  std::vector<Bytes> signed_messages;
  wire.subscribeAll([&](const std::string&, const std::uint8_t* data, std::size_t size) {
    signed_messages.emplace_back(data, data + size);
  });
  for (const Bytes& command : commands) sender.publishRaw("VINE_PRESSURE_CMD", command.data(), command.size());
  wire.dispatch(0);
  // The seeds must verify, or fuzzing would never get past the MAC check.
  bus::InMemoryBus check_wire;
  bus::AuthenticatedBus receiver(check_wire, key, [] { return fuzz::kSeedClockUtime; });
  receiver.subscribeRaw("VINE_PRESSURE_CMD", [](const std::string&, const std::uint8_t*, std::size_t) {});
  for (const Bytes& message : signed_messages) check_wire.publishRaw("VINE_PRESSURE_CMD", message.data(), message.size());
  check_wire.dispatch(0);
  if (receiver.rejections("VINE_PRESSURE_CMD").accepted != static_cast<std::int64_t>(signed_messages.size()))
    throw std::runtime_error("signed seeds do not verify");
  for (std::size_t i = 0; i < signed_messages.size(); ++i) {
    Bytes one, replayed;
    appendFramed(one, signed_messages[i]);
    replayed = one;
    appendFramed(replayed, signed_messages[i]);
    writeSeed(out, prefix + "-signed-" + std::to_string(i), one);
    writeSeed(out, prefix + "-replayed-" + std::to_string(i), replayed);
  }
  Bytes sequence;
  for (const Bytes& message : signed_messages) appendFramed(sequence, message);
  writeSeed(out, prefix + "-sequence", sequence);
}

/// The log's first `events` events, whole, then copies cut inside the last one and with a
/// damaged sync word.
void writeLogSeeds(const fs::path& out, const std::string& log, int events) {
  vine::bus::LcmLogReader reader(log);
  vine::bus::LogEvent event;
  std::uint64_t end = 0;
  for (int i = 0; i < events && reader.next(event, [](const std::string& c) { return c != "VINE_CAMERA"; }); ++i)
    end = reader.offset();
  std::ifstream stream(log, std::ios::binary);
  Bytes head(end);
  stream.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(end));
  const std::string stem = fs::path(log).stem().string();
  writeSeed(out, stem + "-head", head);
  if (head.size() > 10) {
    writeSeed(out, stem + "-cut", Bytes(head.begin(), head.end() - 7));
    Bytes damaged = head;
    damaged[damaged.size() / 2] ^= 0xFF;
    writeSeed(out, stem + "-damaged", damaged);
  }
}

Bytes frame(const Bytes& payload) {
  Bytes out(VB_MAX_FRAME);
  out.resize(vb_encode_frame(payload.data(), static_cast<std::uint8_t>(payload.size()), out.data()));
  return out;
}

/// The BNO055 seed must reach the streaming state and give a reading (chunks as the target reads them).
void requireBno055Reading(const Bytes& chunks) {
  vine::nodes::Bno055Protocol protocol;
  bool read = false;
  std::int64_t now_us = 0;
  for (std::size_t at = 0; at < chunks.size(); at += 1 + chunks[at], now_us += 10'000) {
    static_cast<void>(protocol.nextRequest(now_us));
    read = protocol.feed(chunks.data() + at + 1, chunks[at], now_us).has_value() || read;
  }
  if (!read) throw std::runtime_error("the BNO055 seed gives no reading");
}

void writeSerialSeeds(const fs::path& out) {
  // Host -> board: valve frames (the host's own encoder) and a zero request.
  Bytes host_stream;
  for (int k = 0; k < 4; ++k) {
    vine::nodes::ValveDrive drive;
    drive.spam = {0.25 * k, -0.5, 1.0};
    drive.main_tube = k % 2 ? 0.1 : -1.0;
    std::uint8_t encoded[VB_MAX_FRAME];
    const std::size_t n = vine::nodes::encodeValveFrame(drive, static_cast<std::uint8_t>(k), encoded);
    host_stream.insert(host_stream.end(), encoded, encoded + n);
  }
  writeSeed(out / "valve_board", "valve-frames", host_stream);
  writeSeed(out / "valve_board", "zero-request", frame({VB_TYPE_ZERO, 9}));
  // Board -> host: pressure frames and a zero acknowledgement.
  Bytes pressures{VB_TYPE_PRESSURES, 3, 0x10, 0x27, VB_STATUS_ZEROED};
  for (int k = 0; k < VB_CHANNELS; ++k) {
    pressures.push_back(static_cast<std::uint8_t>(250 * (k + 1) & 0xFF));
    pressures.push_back(static_cast<std::uint8_t>((250 * (k + 1)) >> 8));
  }
  Bytes board_stream = frame(pressures);
  const Bytes zeroed = frame({VB_TYPE_ZEROED, 9});
  board_stream.insert(board_stream.end(), zeroed.begin(), zeroed.end());
  writeSeed(out / "valve_link_host", "pressure-and-zeroed", board_stream);
  // BNO055: chip id, three write acknowledgements, two data bursts (chunks: length, bytes).
  namespace b = vine::nodes::bno055;
  Bytes burst{b::kReadResponse, 22, 0x00, 0x40};  // quaternion w = 1 (2^14 LSB), x = y = z = 0
  burst.resize(4 + 6 + 6, 0);
  for (std::uint8_t byte : {0x00, 0x00, 0x00, 0x00, 0xD5, 0x03}) burst.push_back(byte);  // gravity z 9.81
  burst.push_back(25);                                                                  // temperature
  burst.push_back(0xFF);                                                                // calibration
  Bytes chip{3, b::kReadResponse, 1, b::kChipId};
  for (int k = 0; k < 3; ++k) chip.insert(chip.end(), {2, b::kStatusResponse, b::kWriteSuccess});
  for (int k = 0; k < 2; ++k) {
    chip.push_back(static_cast<std::uint8_t>(burst.size()));
    chip.insert(chip.end(), burst.begin(), burst.end());
  }
  writeSeed(out / "bno055", "configure-and-stream", chip);
  requireBno055Reading(chip);
  // The serial tracker's lines.
  for (const bool valid : {true, false}) {
    vine::nodes::SerialTrackerReport report;
    report.sequence = 41;
    report.u_px = 320.25;
    report.v_px = 233.5;
    report.valid = valid;
    report.quality = valid ? 0.875 : 0.0;
    const std::string line = vine::nodes::serialTrackerLine(report);
    writeSeed(out / "serial_tracker", valid ? "valid" : "lost", Bytes(line.begin(), line.end()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Writes the fuzz targets' seed corpora from the recorded logs and the protocol encoders "
               "(docs/fuzzing.md)."};
  std::string out;
  std::vector<std::string> logs;
  int per_channel = 3;
  app.add_option("output", out, "directory to write <target>/<seed> files into")->required();
  app.add_option("logs", logs, "LCM logs (data/logs/*.lcmlog) to take messages from")->required()->check(CLI::ExistingFile);
  app.add_option("--per-channel", per_channel, "messages kept per channel and log")->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);
  try {
    // Replaces what an earlier run wrote (only the targets' own folders).
    for (const char* target : {"bus_messages", "authenticated_bus", "lcm_log", "valve_link_host", "valve_board",
                               "bno055", "serial_tracker"})
      fs::remove_all(fs::path(out) / target);
    for (const std::string& log : logs) {
      const std::string stem = fs::path(log).stem().string();
      const auto events = eventsByChannel(log, per_channel);
      for (const auto& [channel, messages] : events)
        for (std::size_t i = 0; i < messages.size(); ++i)
          writeSeed(fs::path(out) / "bus_messages", stem + "-" + channel + "-" + std::to_string(i), messages[i]);
      if (const auto commands = events.find("VINE_PRESSURE_CMD"); commands != events.end())
        writeSignedSeeds(fs::path(out) / "authenticated_bus", stem, commands->second);
      writeLogSeeds(fs::path(out) / "lcm_log", log, 40);
    }
    writeSerialSeeds(out);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "vine_fuzz_seeds: %s\n", error.what());
    return 2;
  }
  return 0;
}
