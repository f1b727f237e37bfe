// `vine plot LOG --out DIR`: the run's plots from an LCM log (run_plots.hpp, the code path of
// `vine demo`); `vine plot LOG --csv CHANNEL --output FILE`: every field of every message on
// one channel as CSV columns (arrays flattened with indices; the type is found from the
// messages' LCM fingerprint, so any Vine channel works).
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/run_plots.hpp"
#include "vine/bus/lcm_log.hpp"
#include "vine/demand.hpp"
#include "vine/visp/camera_file.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine_lcm/field_visitors.hpp"

namespace vine::cli {
namespace {

struct PlotOptions {
  std::string log_path;
  std::string out_dir;
  std::string camera_path = "config/cameras/tip_fisheye_170.yaml";
  std::string csv_channel;
  std::string output_path;
  bool accept_truncated = false;
};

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

void runCsv(const PlotOptions& o) {
  if (o.output_path.empty()) throw InvalidInput("--csv: needs --output FILE");
  bus::LcmLogReader reader(o.log_path);
  bus::LogEvent e;
  std::vector<std::vector<std::uint8_t>> messages;
  std::int64_t events = 0;
  while (reader.next(e, [&](const std::string& c) { return c == o.csv_channel; })) {
    ++events;
    if (e.channel == o.csv_channel) messages.push_back(std::move(e.data));
  }
  reportLogDefect("vine plot", o.log_path, reader.defect(), events, o.accept_truncated);
  if (messages.empty()) throw InvalidInput(o.log_path + ": no messages on channel '" + o.csv_channel + "'");
  std::int64_t dropped = 0;
  const std::string text = channelCsv(messages, o.log_path + ": channel " + o.csv_channel, dropped);
  io::writeTextFileAtomically(o.output_path, text);
  printJson({{"channel", o.csv_channel}, {"rows", static_cast<std::int64_t>(messages.size()) - dropped},
             {"dropped", dropped}, {"output", o.output_path}});
}

void runPlot(const PlotOptions& o) {
  if (!o.csv_channel.empty()) return runCsv(o);
  if (o.out_dir.empty()) throw InvalidInput("vine plot: give --out DIR (plots) or --csv CHANNEL --output FILE");
  const KannalaBrandtCamera camera = visp::loadCameraYaml(o.camera_path);
  tools::RunPlots plots(camera);
  bus::LcmLogReader reader(o.log_path);
  bus::LogEvent e;
  std::int64_t events = 0;
  while (reader.next(e, [&](const std::string& c) { return plots.wants(c); })) {
    ++events;
    if (!e.data.empty()) plots.add(e.utime, e.channel, e.data.data(), e.data.size());
  }
  reportLogDefect("vine plot", o.log_path, reader.defect(), events, o.accept_truncated);
  std::filesystem::create_directories(o.out_dir);
  const std::vector<std::string> written = plots.write(o.out_dir);
  if (written.empty()) throw InvalidInput(o.log_path + ": nothing to plot (no servo, pressure, truth or feature messages)");
  printJson({{"log", o.log_path}, {"events", events}, {"dropped", plots.dropped()}, {"plots", written}});
}

}  // namespace

void addPlotCommands(CLI::App& app) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* plot = app.add_subcommand("plot", "PNG plots of a run from its LCM log, or one channel as CSV");
  plot->add_option("log", o->log_path, "LCM log")->required();
  plot->add_option("--out", o->out_dir, "Folder for the PNG plots");
  plot->add_option("--camera", o->camera_path, "Camera YAML (the camera view: its size without a frame, the principal point as the target s*)")->capture_default_str();
  plot->add_option("--csv", o->csv_channel, "Export this channel as CSV (every field a column) instead of plotting");
  plot->add_option("--output", o->output_path, "CSV file (with --csv)");
  plot->add_flag("--accept-truncated", o->accept_truncated,
                 "A log corrupt inside: use the events before the defect (warning, not exit 2). A truncated last event "
                 "(the logger stopped mid-event) is always only a warning");
  plot->callback([o] { runPlot(*o); });
}

}  // namespace vine::cli
