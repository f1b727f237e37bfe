// A run's plots (tools/run_plots.hpp, `vine demo` and `vine plot`) and the evaluation's
// plots (tools/evaluate_plots.hpp, `vine evaluate`) called directly: figures are written
// for the data given, and a malformed message is counted and skipped.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "support/run_command.hpp"
#include "vine/bus/message_bus.hpp"
#include "vine/tools/evaluate_plots.hpp"
#include "vine/tools/run_plots.hpp"

namespace vine::tools {
namespace {

template <typename Message>
std::vector<std::uint8_t> encoded(const Message& m) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

bool written(const std::vector<std::string>& files, const std::string& name) {
  return std::any_of(files.begin(), files.end(),
                     [&](const std::string& f) { return std::filesystem::path(f).filename() == name; });
}

TEST(RunPlots, PressuresArePlottedAndAMalformedMessageIsCountedAndSkipped) {
  const std::string dir = testing::makeTemporaryDirectory("run_plots");
  RunPlots plots{KannalaBrandtCamera{}};
  for (int k = 0; k < 20; ++k) {
    vine_lcm::pressure_state_t s{};
    s.utime = 1000000 + 10000 * k;
    for (int i = 0; i < 3; ++i) {
      s.setpoint_spam_pressure_kpa[i] = 1.0 + i;
      s.measured_spam_pressure_kpa[i] = 0.9 + i;
    }
    const std::vector<std::uint8_t> bytes = encoded(s);
    plots.add(s.utime, bus::channels::kPressureState, bytes.data(), bytes.size());
  }
  const std::uint8_t garbage[5] = {1, 2, 3, 4, 5};
  plots.add(1300000, bus::channels::kPressureState, garbage, sizeof garbage);
  EXPECT_EQ(plots.dropped(), 1);
  const std::vector<std::string> files = plots.write(dir);
  EXPECT_TRUE(written(files, "pressures.png"));
  EXPECT_TRUE(testing::fileExists(dir + "/pressures.pdf"));
  EXPECT_FALSE(written(files, "angular_error.png"));  // no servo status: not written
}

TEST(EvaluatePlots, TheThreeFiguresOfASweep) {
  const std::string dir = testing::makeTemporaryDirectory("evaluate_plots");
  std::vector<experiments::RunResult> results(4);
  for (std::size_t k = 0; k < results.size(); ++k) {
    experiments::RunResult& r = results[k];
    r.id = "run" + std::to_string(k);
    r.factors = {{"growth_rate_ratio", 0.8 + 0.1 * static_cast<double>(k)}};
    experiments::TargetResult t;
    t.kind = "light";
    t.reached = k != 3;
    t.time_s = t.reached ? 10.0 + static_cast<double>(k) : -1.0;
    t.closest_approach_m = t.reached ? 0.01 : 0.2;
    r.targets = {t};
    if (!t.reached) r.cause = "near miss";
  }
  const std::vector<std::string> files = writeEvaluatePlots(results, dir);
  ASSERT_EQ(files.size(), 3u);
  for (const std::string& f : files) EXPECT_TRUE(testing::fileExists(f)) << f;
  EXPECT_TRUE(written(files, "failures_by_cause.png"));
}

}  // namespace
}  // namespace vine::tools
