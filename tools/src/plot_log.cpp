#include "vine/tools/plot_log.hpp"

#include <filesystem>

#include "vine/bus/lcm_log.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/tools/command_outcome.hpp"
#include "vine/tools/run_plots.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine_lcm/field_visitors.hpp"

namespace vine::tools {
namespace {

struct HeaderWriter {
  std::string& out;
  template <typename X>
  void field(const std::string& name, const X&) {
    absent(name);
  }
  void absent(const std::string& name) {
    if (!out.empty()) out += ',';
    out += name;
  }
};

struct RowWriter {
  std::string& out;
  bool first = true;
  void separator() {
    if (!first) out += ',';
    first = false;
  }
  void field(const std::string&, double x) { separator(), io::appendNumber(out, x); }
  void field(const std::string&, float x) { separator(), io::appendNumber(out, x); }
  void field(const std::string&, bool x) { separator(), out += x ? '1' : '0'; }
  void field(const std::string&, const std::string& s) {
    separator();
    if (s.find_first_of(",\"\n") == std::string::npos) {
      out += s;
      return;
    }
    out += '"';
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    out += '"';
  }
  template <typename X>
  void field(const std::string&, const X& integer) {
    separator();
    out += std::to_string(static_cast<long long>(integer));
  }
  void absent(const std::string&) { separator(); }
};

std::int64_t fingerprint(const std::vector<std::uint8_t>& data) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8 && i < data.size(); ++i) v = (v << 8) | data[i];
  return static_cast<std::int64_t>(v);
}

/// The log's messages on `channel` as CSV text; `dropped` counts those that fail decoding.
std::string channelCsv(const std::vector<std::vector<std::uint8_t>>& messages, const std::string& where,
                       std::int64_t& dropped) {
  std::string text;
  bool known = false;
  const std::int64_t hash = fingerprint(messages.front());
  vine_lcm_fields::forEachMessageType([&](auto prototype) {
    using T = decltype(prototype);
    if (known || T::getHash() != hash) return;
    known = true;
    bus::ChannelCounters counters;
    std::string header;
    HeaderWriter names{header};
    vine_lcm_fields::visitFields(T{}, "", names);  // variable-length slots: all absent in T{}
    text = header + "\n";
    for (const auto& data : messages) {
      if (auto m = bus::decodeChecked<T>(data.data(), data.size(), counters)) {
        RowWriter row{text};
        vine_lcm_fields::visitFields(*m, "", row);
        text += '\n';
      }
    }
    dropped = counters.dropped();
  });
  if (!known) throw InvalidInput(where + ": not a Vine message type (unknown LCM fingerprint)");
  return text;
}

nlohmann::json runCsv(const PlotOptions& o) {
  if (o.output_path.empty()) throw InvalidInput("--csv: needs --output FILE");
  bus::LcmLogReader reader(o.log_path);
  bus::LogEvent e;
  std::vector<std::vector<std::uint8_t>> messages;
  std::int64_t events = 0;
  while (reader.next(e, [&](const std::string& c) { return c == o.csv_channel; })) {
    ++events;
    if (e.channel == o.csv_channel) messages.push_back(std::move(e.data));
  }
  checkLogDefect("vine plot", o.log_path, reader.defect(), events, o.accept_truncated);
  if (messages.empty()) throw InvalidInput(o.log_path + ": no messages on channel '" + o.csv_channel + "'");
  std::int64_t dropped = 0;
  const std::string text = channelCsv(messages, o.log_path + ": channel " + o.csv_channel, dropped);
  io::writeTextFileAtomically(o.output_path, text);
  return {{"channel", o.csv_channel}, {"rows", static_cast<std::int64_t>(messages.size()) - dropped},
          {"dropped", dropped}, {"output", o.output_path}};
}

}  // namespace

nlohmann::json runPlot(const PlotOptions& o) {
  if (!o.csv_channel.empty()) return runCsv(o);
  if (o.out_dir.empty()) throw InvalidInput("vine plot: give --out DIR (plots) or --csv CHANNEL --output FILE");
  const KannalaBrandtCamera camera = visp::loadCameraYaml(o.camera_path);
  RunPlots plots(camera);
  bus::LcmLogReader reader(o.log_path);
  bus::LogEvent e;
  std::int64_t events = 0;
  while (reader.next(e, [&](const std::string& c) { return plots.wants(c); })) {
    ++events;
    if (!e.data.empty()) plots.add(e.utime, e.channel, e.data.data(), e.data.size());
  }
  checkLogDefect("vine plot", o.log_path, reader.defect(), events, o.accept_truncated);
  std::filesystem::create_directories(o.out_dir);
  const std::vector<std::string> written = plots.write(o.out_dir);
  if (written.empty()) throw InvalidInput(o.log_path + ": nothing to plot (no servo, pressure, truth or feature messages)");
  return {{"log", o.log_path}, {"events", events}, {"dropped", plots.dropped()}, {"plots", written}};
}


}  // namespace vine::tools
