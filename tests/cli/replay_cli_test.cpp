// `vine replay` and `vine plot` as a user runs them on the recorded runs in data/logs/: replay
// reproduces the recorded commands; a changed gain is caught at its first divergence (exit 1);
// a log cut in its last event is read with a warning naming the byte offset (exit 0), a log
// corrupt inside is refused with it (exit 2, nothing written); malformed messages are dropped and counted;
// plots and CSV are written with the documented names and header.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>

#include "support/figure_check.hpp"
#include "support/run_command.hpp"
#include "vine/bus/lcm_log.hpp"
#include "vine_lcm/camera_image_t.hpp"
#include "vine_lcm/image_feature_t.hpp"

namespace vine {
namespace {

using testing::CommandResult;
using testing::runCommand;

const std::string kVine = VINE_CLI;
const std::string kSource = VINE_SOURCE_DIR;
const std::string kFig19 = kSource + "/data/logs/fig19_grow_to_light.lcmlog";

CommandResult vine(const std::string& args) { return runCommand("cd " + kSource + " && " + kVine + " " + args); }

std::vector<std::string> dataLogs() {
  std::vector<std::string> logs;
  for (const auto& entry : std::filesystem::directory_iterator(kSource + "/data/logs")) {
    if (entry.path().extension() == ".lcmlog") logs.push_back(entry.path().string());
  }
  std::sort(logs.begin(), logs.end());
  return logs;
}

/// Byte offsets where the log's events start (the strict reader's own walk).
std::vector<std::uint64_t> eventOffsets(const std::string& path) {
  bus::LcmLogReader reader(path);
  bus::LogEvent e;
  std::vector<std::uint64_t> offsets;
  while (reader.next(e, [](const std::string&) { return false; })) offsets.push_back(e.offset);
  EXPECT_FALSE(reader.defect());
  return offsets;
}

/// One LCM log event (sync word, event number, timestamp, lengths, channel, data).
std::string eventBytes(const std::string& channel, const std::vector<std::uint8_t>& data) {
  std::string e;
  const auto be = [&e](std::uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) e += static_cast<char>((v >> (8 * i)) & 0xff);
  };
  be(bus::LcmLogReader::kSyncWord, 4);
  be(0, 8);
  be(1'000'000, 8);
  be(channel.size(), 4);
  be(data.size(), 4);
  return e + channel + std::string(data.begin(), data.end());
}

void expectOneLineError(const CommandResult& r, const std::string& part) {
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(ReplayCli, EveryDataLogReproducesItsRecordedCommands) {
  const std::vector<std::string> logs = dataLogs();
  ASSERT_GE(logs.size(), 3u);
  for (const std::string& log : logs) {
    SCOPED_TRACE(log);
    EXPECT_LT(std::filesystem::file_size(log), 3'000'000u);  // the repository's budget (data/logs/README.md)
    const CommandResult r = vine("replay " + log + " --compare");
    ASSERT_EQ(r.exit_status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j.at("divergence").is_null()) << j;
    EXPECT_GT(j.at("steps").get<int>(), 500);
    EXPECT_EQ(j.at("commands"), j.at("recorded_commands"));
    EXPECT_EQ(j.at("missing_inputs").get<int>(), 0);
    EXPECT_EQ(j.at("dropped").get<int>(), 0);
  }
}

// A multi-process logger records messages in its own receive order, not the servo's: the
// statuses name their inputs by sequence and utime, so any order of the log replays the same.
TEST(ReplayCli, LoggerOrderDoesNotMatter) {
  const std::string bytes = testing::readFile(kFig19);
  std::vector<std::uint64_t> offsets = eventOffsets(kFig19);
  offsets.push_back(bytes.size());
  std::string shuffled;
  constexpr std::size_t kBlock = 16;  // each block of 16 events in reverse order
  for (std::size_t first = 0; first + 1 < offsets.size(); first += kBlock) {
    const std::size_t last = std::min(first + kBlock, offsets.size() - 1);
    for (std::size_t k = last; k-- > first;) shuffled += bytes.substr(offsets[k], offsets[k + 1] - offsets[k]);
  }
  ASSERT_EQ(shuffled.size(), bytes.size());
  ASSERT_NE(shuffled, bytes);
  const std::string dir = testing::makeTemporaryDirectory("replay_order");
  testing::writeFile(dir + "/shuffled.lcmlog", shuffled);
  const CommandResult r = vine("replay " + dir + "/shuffled.lcmlog --compare");
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("missing_inputs").get<int>(), 0);
}

TEST(ReplayCli, WritesTheReplayedCommandsAsCsvOrLcmLog) {
  const std::string dir = testing::makeTemporaryDirectory("replay_out");
  CommandResult r = vine("replay " + kFig19 + " --output " + dir + "/commands.csv");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const std::string csv = testing::readFile(dir + "/commands.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "utime,sequence,answered_frame_utime,p1_kpa,p2_kpa,p3_kpa,main_tube_kpa");
  const auto commands = nlohmann::json::parse(r.out).at("commands").get<long>();
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), commands + 1);
  r = vine("replay " + kFig19 + " --output " + dir + "/replayed.lcmlog");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  // The replayed log holds the servo's outputs: one command event per replayed command.
  bus::LcmLogReader reader(dir + "/replayed.lcmlog");
  bus::LogEvent e;
  long replayed_commands = 0, statuses = 0;
  while (reader.next(e)) {
    replayed_commands += e.channel == "VINE_PRESSURE_CMD";
    statuses += e.channel == "VINE_SERVO_STATUS";
  }
  EXPECT_FALSE(reader.defect());
  EXPECT_EQ(replayed_commands, commands);
  EXPECT_EQ(statuses, commands);  // the servo commands every step
}

TEST(ReplayCli, ChangedGainFailsAtTheFirstDivergence) {
  const std::string dir = testing::makeTemporaryDirectory("replay_gain");
  std::string servo = testing::readFile(kSource + "/config/servo.yaml");
  servo = std::regex_replace(servo, std::regex("kp_tuned_per_s: [0-9.]+"), "kp_tuned_per_s: 4.0");
  testing::writeFile(dir + "/servo.yaml", servo);
  const CommandResult r = vine("replay " + kFig19 + " --compare --servo-config " + dir + "/servo.yaml");
  EXPECT_EQ(r.exit_status, 1) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("first divergence at utime [0-9]+ us on VINE_PRESSURE_CMD: "
                                                  "spam_pressure_kpa\\[[0-2]\\] recorded [-0-9.e]+, replayed [-0-9.e]+")))
      << r.err;
  const nlohmann::json d = nlohmann::json::parse(r.out).at("divergence");
  EXPECT_NE(d.at("recorded").get<double>(), d.at("replayed").get<double>());
  // Servoing starts after the start-up calibration (strokes do not use the gains).
  EXPECT_GT(d.at("utime").get<std::int64_t>(), 10'000'000);
  // A tolerance wider than any pressure (100 kPa) hides the pressure differences; the states
  // (servoing, aligned, ...) happen to switch at the same steps with half the gain.
  const CommandResult loose = vine("replay " + kFig19 + " --compare --tolerance 100 --servo-config " + dir + "/servo.yaml");
  EXPECT_EQ(loose.exit_status, 0) << loose.out;
}

TEST(ReplayCli, ALogCutInItsLastEventIsReadWithAWarning) {
  const std::vector<std::uint64_t> offsets = eventOffsets(kFig19);
  ASSERT_GT(offsets.size(), 1000u);
  const std::uint64_t cut_event = offsets[offsets.size() / 2];
  const std::string dir = testing::makeTemporaryDirectory("replay_truncated");
  const std::string log = dir + "/truncated.lcmlog";
  std::filesystem::copy_file(kFig19, log);
  std::filesystem::resize_file(log, cut_event + 30);  // in the middle of that event: the logger stopped there
  // The events before the cut are replayed, and reproduce; the cut is a warning (exit 0).
  CommandResult r = vine("replay " + log + " --compare --output " + dir + "/out.csv");
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + log + ": byte " + std::to_string(cut_event) + ": truncated last event"),
            std::string::npos) << r.err;
  EXPECT_TRUE(testing::fileExists(dir + "/out.csv"));
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("defect").at("offset").get<std::uint64_t>(), cut_event);
  EXPECT_EQ(j.at("events").get<std::size_t>(), offsets.size() / 2);
  EXPECT_GT(j.at("steps").get<int>(), 100);
  r = vine("plot " + log + " --out " + dir + "/plots");
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: " + log + ": byte " + std::to_string(cut_event)), std::string::npos) << r.err;
}

TEST(ReplayCli, CorruptLogIsReportedWithTheByteOffset) {
  const std::vector<std::uint64_t> offsets = eventOffsets(kFig19);
  const std::uint64_t bad = offsets[offsets.size() / 3];
  std::string bytes = testing::readFile(kFig19);
  bytes[bad + 1] = static_cast<char>(bytes[bad + 1] ^ 0x55);  // the sync word
  const std::string dir = testing::makeTemporaryDirectory("replay_corrupt");
  testing::writeFile(dir + "/corrupt.lcmlog", bytes);
  expectOneLineError(vine("replay " + dir + "/corrupt.lcmlog"), "byte " + std::to_string(bad) + ": bad sync word");
  expectOneLineError(vine("plot " + dir + "/corrupt.lcmlog --out " + dir + "/plots"), "byte " + std::to_string(bad));
  EXPECT_FALSE(std::filesystem::exists(dir + "/plots"));
  // Not a log at all: byte 0.
  expectOneLineError(vine("replay " + kSource + "/README.md"), "README.md: byte 0: bad sync word");
}

TEST(ReplayCli, MalformedMessagesInsideTheLogAreDroppedAndCounted) {
  // A copy of the log with garbage on the servo's input channels, and a NaN feature, spliced in.
  const std::string dir = testing::makeTemporaryDirectory("replay_malformed");
  const std::string bytes = testing::readFile(kFig19);
  const std::vector<std::uint64_t> offsets = eventOffsets(kFig19);
  vine_lcm::image_feature_t nan_feature{};
  nan_feature.sequence = 1;  // would replace a real one if it were not dropped
  nan_feature.valid = true;
  nan_feature.normalised_xy[0] = std::nan("");
  std::vector<std::uint8_t> encoded(static_cast<std::size_t>(nan_feature.getEncodedSize()));
  nan_feature.encode(encoded.data(), 0, static_cast<int>(encoded.size()));
  const std::size_t at = offsets[10];
  const std::string spliced = bytes.substr(0, at) + eventBytes("VINE_FEATURE", {'g', 'a', 'r', 'b', 'a', 'g', 'e'}) +
                              eventBytes("VINE_WAYPOINTS", std::vector<std::uint8_t>(40, 0xff)) +
                              eventBytes("VINE_SERVO_STATUS", {}) + eventBytes("VINE_FEATURE", encoded) + bytes.substr(at);
  testing::writeFile(dir + "/malformed.lcmlog", spliced);
  const CommandResult r = vine("replay " + dir + "/malformed.lcmlog --compare");
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out).at("dropped").get<int>(), 4);
}

TEST(ReplayCli, BadArgumentsAreNamed) {
  expectOneLineError(vine("replay /no/such.lcmlog"), "/no/such.lcmlog: cannot read the LCM log");
  expectOneLineError(vine("replay " + kFig19 + " --tolerance 0.1"), "--tolerance");
  expectOneLineError(vine("replay " + kFig19 + " --compare --tolerance -1"), "--tolerance: must be >= 0");
  expectOneLineError(vine("replay " + kFig19 + " --servo-config /no/servo.yaml"), "/no/servo.yaml");
  expectOneLineError(vine("replay"), "log");
  expectOneLineError(vine("plot " + kFig19), "give --out DIR");
  expectOneLineError(vine("plot " + kFig19 + " --csv VINE_NOPE --output /tmp/x.csv"), "no messages on channel 'VINE_NOPE'");
  expectOneLineError(vine("plot " + kFig19 + " --csv VINE_IMU"), "--csv: needs --output");
}

// How data/logs/ was recorded: `vine demo --log-channels` keeps only the named channels and
// --servo-rate steps the servo less often (Fig. 17: a short run; exit 1, its lights are far).
TEST(ReplayCli, DemoRecordsOnlyTheNamedChannels) {
  const std::string dir = testing::makeTemporaryDirectory("demo_channels");
  const CommandResult r = vine("demo --lockstep --servo-rate 50 --scenario config/scenarios/fig17_step_15deg.yaml "
                               "--log-channels VINE_SERVO_STATUS,VINE_PRESSURE_CMD --out " + dir);
  EXPECT_EQ(r.exit_status, 1) << r.err;
  bus::LcmLogReader reader(dir + "/vine.lcmlog");
  bus::LogEvent e;
  std::map<std::string, long> counts;
  while (reader.next(e)) ++counts[e.channel];
  EXPECT_FALSE(reader.defect());
  ASSERT_EQ(counts.size(), 2u);
  EXPECT_EQ(counts["VINE_SERVO_STATUS"], counts["VINE_PRESSURE_CMD"]);
  EXPECT_NEAR(counts["VINE_SERVO_STATUS"], 50 * nlohmann::json::parse(r.out).at("simulated_s").get<double>(), 2.0);
  expectOneLineError(vine("demo --lockstep --servo-rate 300 --out " + dir + "/x"), "--servo-rate: must divide");
  EXPECT_FALSE(std::filesystem::exists(dir + "/x"));
}

TEST(PlotCli, WritesThePlotsOfALog) {
  const std::string dir = testing::makeTemporaryDirectory("plot") + "/plots";
  const CommandResult r = vine("plot " + kSource + "/data/logs/target_lost_reacquired.lcmlog --out " + dir);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("plots").size(), 6u) << j;
  for (const char* name : {"angular_error", "pixel_error", "pressures", "beta", "tip_path", "camera_view"}) {
    const std::string path = dir + "/" + name + ".png";
    ASSERT_TRUE(testing::fileExists(path)) << path;
    EXPECT_GT(std::filesystem::file_size(path), 5000u) << path;
  }
}

/// The log with the events on `drop` left out and `extra` (whole events) put first.
std::string filteredLog(const std::string& path, const std::string& drop, const std::string& extra) {
  bus::LcmLogReader reader(path);
  bus::LogEvent e;
  const std::string bytes = testing::readFile(path);
  std::string out = extra;
  std::uint64_t start = 0;
  bool keep = true;
  while (reader.next(e, [](const std::string&) { return false; })) {
    if (keep && e.offset > start) out += bytes.substr(start, e.offset - start);
    start = e.offset;
    keep = e.channel != drop;
  }
  if (keep) out += bytes.substr(start);
  return out;
}

/// Width and height from a PNG's IHDR chunk.
std::pair<int, int> pngSize(const std::string& path) {
  const std::string b = testing::readFile(path);
  const auto be32 = [&b](std::size_t at) {
    return (std::uint8_t(b[at]) << 24) | (std::uint8_t(b[at + 1]) << 16) | (std::uint8_t(b[at + 2]) << 8) | std::uint8_t(b[at + 3]);
  };
  return {be32(16), be32(20)};
}

/// The pixels of the valid features in a log, in order ((u, v) [px]).
std::vector<std::array<double, 2>> validFeaturePixels(const std::string& path) {
  bus::LcmLogReader reader(path);
  bus::LogEvent e;
  std::vector<std::array<double, 2>> uv;
  while (reader.next(e, [](const std::string& c) { return c == "VINE_FEATURE"; })) {
    vine_lcm::image_feature_t f;
    if (e.channel != "VINE_FEATURE" || f.decode(e.data.data(), 0, static_cast<int>(e.data.size())) < 0) continue;
    if (f.valid) uv.push_back({f.pixel_uv[0], f.pixel_uv[1]});
  }
  return uv;
}

/// camera_view.json's panel and its series by role: "image", "track", "start", "end", "target".
nlohmann::json cameraView(const std::string& dir) {
  const nlohmann::json figure = nlohmann::json::parse(testing::readFile(dir + "/camera_view.json"));
  nlohmann::json view = {{"panel", figure.at("panels").at(0)}};
  for (const nlohmann::json& s : view["panel"].at("series")) {
    const std::string label = s.at("label");
    if (s.at("kind") == "image") view["image"] = s;
    if (s.at("kind") == "line" && label.rfind("feature track", 0) == 0) view["track"] = s;
    if (label == "start" || label == "end") view[label] = s;
    if (label.rfind("target s*", 0) == 0) view["target"] = s;
  }
  return view;
}

// A real robot's log has no ground truth: replay still reproduces it and the plots that need
// truth are left out; a camera frame in the log becomes the camera view's background.
TEST(PlotCli, LogsWithoutTruthAndWithACameraFrame) {
  vine_lcm::camera_image_t frame{};
  frame.utime = 1'000'000;
  frame.width = 64;
  frame.height = 48;
  frame.channels = 1;
  frame.data.assign(64 * 48, 200);
  frame.data_size = 64 * 48;
  std::vector<std::uint8_t> encoded(static_cast<std::size_t>(frame.getEncodedSize()));
  frame.encode(encoded.data(), 0, static_cast<int>(encoded.size()));
  const std::string dir = testing::makeTemporaryDirectory("plot_robot");
  testing::writeFile(dir + "/robot.lcmlog", filteredLog(kFig19, "VINE_SIM_TRUTH", eventBytes("VINE_CAMERA", encoded)));
  CommandResult r = vine("replay " + dir + "/robot.lcmlog --compare");
  EXPECT_EQ(r.exit_status, 0) << r.err;
  r = vine("plot " + dir + "/robot.lcmlog --out " + dir + "/plots");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_FALSE(testing::fileExists(dir + "/plots/tip_path.png"));
  EXPECT_TRUE(testing::fileExists(dir + "/plots/beta.png"));  // the servo's estimate alone
  // The camera view is drawn as every figure is: its data (camera_view.json) with the frame
  // itself beside it as a plain PNG (grey, as it came), the valid features' track in pixels
  // with its start and end, and the servo's target s* (the --camera's principal point).
  EXPECT_EQ(pngSize(dir + "/plots/camera_view_frame.png"), std::make_pair(64, 48));
  EXPECT_EQ(testing::readFile(dir + "/plots/camera_view_frame.png").at(25), 0) << "PNG colour type: grey";
  const nlohmann::json view = cameraView(dir + "/plots");
  const nlohmann::json& image = view.at("image");
  EXPECT_EQ(image.at("file"), "camera_view_frame.png");
  EXPECT_EQ(image.at("x"), nlohmann::json::array({-0.5, 63.5}));
  EXPECT_EQ(image.at("y"), nlohmann::json::array({-0.5, 47.5}));
  EXPECT_EQ(view.at("panel").at("x_range"), nlohmann::json::array({-0.5, 63.5}));
  EXPECT_EQ(view.at("track").at("x").size(), validFeaturePixels(kFig19).size());
  EXPECT_EQ(view.at("track").at("x").front(), validFeaturePixels(kFig19).front()[0]);
  EXPECT_EQ(view.at("end").at("y").front(), validFeaturePixels(kFig19).back()[1]);
  EXPECT_EQ(view.at("target").at("x").front(), 319.5);
  EXPECT_EQ(view.at("target").at("y").front(), 239.5);
  const CommandResult check = testing::checkFigures(kSource, {dir + "/plots/camera_view.png"});
  EXPECT_EQ(check.exit_status, 0) << check.out << check.err;  // draws the frame under the track
  EXPECT_TRUE(testing::fileExists(dir + "/plots/camera_view.pdf"));
  // Without a frame: image axes of the camera file's size, no picture.
  r = vine("plot " + kFig19 + " --out " + dir + "/plots_sim");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json blank = cameraView(dir + "/plots_sim");
  EXPECT_FALSE(blank.contains("image"));
  EXPECT_FALSE(testing::fileExists(dir + "/plots_sim/camera_view_frame.png"));
  EXPECT_EQ(blank.at("panel").at("x_range"), nlohmann::json::array({-0.5, 639.5}));
  EXPECT_EQ(blank.at("panel").at("y_range"), nlohmann::json::array({-0.5, 479.5}));
  EXPECT_TRUE(blank.at("panel").at("image_axes").get<bool>());
  EXPECT_GT(std::filesystem::file_size(dir + "/plots_sim/camera_view.png"), 5000u);
}

TEST(PlotCli, ExportsAnyChannelAsCsvWithEveryField) {
  const std::string dir = testing::makeTemporaryDirectory("plot_csv");
  CommandResult r = vine("plot " + kFig19 + " --csv VINE_PRESSURE_CMD --output " + dir + "/cmd.csv");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  std::string csv = testing::readFile(dir + "/cmd.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "utime,sequence,answered_frame_utime,spam_pressure_kpa[0],spam_pressure_kpa[1],spam_pressure_kpa[2],"
            "main_tube_pressure_kpa");
  const auto rows = nlohmann::json::parse(r.out).at("rows").get<long>();
  EXPECT_GT(rows, 500);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), rows + 1);
  r = vine("plot " + kFig19 + " --csv VINE_SERVO_STATUS --output " + dir + "/status.csv");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  csv = testing::readFile(dir + "/status.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* column : {"utime,state,", "image_jacobian[1][2]", "beta_held", "kp_per_s", "growth_state_utime",
                             "designations_received", "operator_command"}) {
    EXPECT_NE(header.find(column), std::string::npos) << column << " in " << header;
  }
  // Every row has as many fields as the header.
  const std::string second = csv.substr(header.size() + 1, csv.find('\n', header.size() + 1) - header.size() - 1);
  EXPECT_EQ(std::count(second.begin(), second.end(), ','), std::count(header.begin(), header.end(), ','));
}

}  // namespace
}  // namespace vine
