// `vine evaluate` as a user runs it: a small sweep over the user's own scenarios (one that
// cannot succeed: its light is 2 m away), whose failure is recorded with a named cause while
// the sweep goes on; a timeout recorded as a failure; --resume and --list-jobs; bad input
// (exit 2, a message naming the option or file, nothing written).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "support/figure_check.hpp"
#include "support/run_command.hpp"
#include "vine/sim/scenario_yaml.hpp"

namespace vine {
namespace {

using testing::CommandResult;

const std::string kSource = VINE_SOURCE_DIR;

CommandResult vine(const std::string& args) { return testing::runCommand("cd " + kSource + " && " VINE_CLI " " + args); }

/// Fig. 19's scenario, short, with its light moved to `light_m` (Base frame), written into dir.
void writeScenario(const std::string& dir, const std::string& name, const std::string& light_m, double duration_s) {
  std::string text = testing::readFile(kSource + "/config/scenarios/fig19_grow_to_light.yaml");
  text = std::regex_replace(text, std::regex("duration_s: [0-9.]+"), "duration_s: " + std::to_string(duration_s));
  text = std::regex_replace(text, std::regex("position_m: \\[-0.11, -0.04, 0.36\\]"), "position_m: " + light_m);
  text = std::regex_replace(text, std::regex("\\.\\./"), kSource + "/config/");
  text = std::regex_replace(text, std::regex("name: fig19_grow_to_light"), "name: " + name);
  testing::writeFile(dir + "/" + name + ".yaml", text);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::size_t column(const std::vector<std::string>& header_fields, const std::string& name) {
  return static_cast<std::size_t>(std::find(header_fields.begin(), header_fields.end(), name) - header_fields.begin());
}

std::vector<std::string> fields(const std::string& line) {  // no quoted commas in the fields read here
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  return out;
}

TEST(CliEvaluate, SweepRecordsEveryRunAndNamesTheCauseOfEachFailure) {
  const std::string scenarios = testing::makeTemporaryDirectory("evaluate_scenarios");
  writeScenario(scenarios, "a_short", "[-0.11, -0.04, 0.36]", 2.0);
  writeScenario(scenarios, "b_impossible", "[0.05, 0.0, 2.0]", 2.0);  // beyond any growth
  const std::string out = testing::makeTemporaryDirectory("evaluate") + "/sweep";
  const std::string args = "evaluate --scenarios " + scenarios + " --jobs 2 --max-calibration-s 20 --out " + out;
  const CommandResult r = vine(args);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const nlohmann::json printed = nlohmann::json::parse(r.out);
  EXPECT_EQ(printed["runs"], 2);
  for (const char* file : {"results.csv", "summary.md", "jobs.txt", "success_vs_factors.png", "failures_by_cause.png",
                           "reach_histograms.png", "runs/a_short/summary.json", "runs/b_impossible/summary.json",
                           "runs/b_impossible/run.json"}) {
    EXPECT_TRUE(testing::fileExists(out + "/" + file)) << file;
  }
  // The plots have titles that fit and units on their axes (a failure's cause in the legend).
  const CommandResult figures = testing::checkFigures(
      kSource, {out + "/success_vs_factors.png", out + "/failures_by_cause.png", out + "/reach_histograms.png"});
  EXPECT_EQ(figures.exit_status, 0) << figures.out << figures.err;
  const std::vector<std::string> csv = lines(testing::readFile(out + "/results.csv"));
  ASSERT_EQ(csv.size(), 3u);
  const std::vector<std::string> header = fields(csv[0]);
  const std::vector<std::string> impossible = fields(csv[2]);
  EXPECT_EQ(impossible[column(header, "id")], "b_impossible");
  EXPECT_EQ(impossible[column(header, "success")], "0");
  EXPECT_EQ(impossible[column(header, "target1_reached")], "0");
  EXPECT_FALSE(impossible[column(header, "cause")].empty()) << csv[2];
  EXPECT_FALSE(impossible[column(header, "target1_closest_approach_m")].empty());
  EXPECT_EQ(std::stod(impossible[column(header, "start_alpha")]), 0.4);
  EXPECT_GT(printed["failures_by_cause"].size(), 0u) << r.out;
  const std::string md = testing::readFile(out + "/summary.md");
  EXPECT_NE(md.find("| targets reached |"), std::string::npos) << md;
  EXPECT_NE(md.find(impossible[column(header, "cause")]), std::string::npos) << md;

  // --resume runs nothing again and gives the same results; a finished folder is not overwritten.
  const CommandResult resumed = vine(args + " --resume");
  ASSERT_EQ(resumed.exit_status, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("0 to run"), std::string::npos) << resumed.err;
  EXPECT_EQ(lines(testing::readFile(out + "/results.csv")), csv);
  const CommandResult again = vine(args);
  EXPECT_EQ(again.exit_status, 2);
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
}

TEST(CliEvaluate, TimeoutIsARecordedFailure) {
  const std::string scenarios = testing::makeTemporaryDirectory("evaluate_timeout");
  writeScenario(scenarios, "slow", "[-0.11, -0.04, 0.36]", 30.0);
  const std::string out = testing::makeTemporaryDirectory("evaluate") + "/timeout";
  const CommandResult r = vine("evaluate --scenarios " + scenarios + " --jobs 1 --timeout-s 0.5 --out " + out);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(testing::readFile(out + "/summary.md").find("| timed out | 1 | slow |"), std::string::npos);
  EXPECT_NE(testing::readFile(out + "/runs/slow/run.json").find("timed out after 0.5 s"), std::string::npos);
}

TEST(CliEvaluate, ListJobsWritesLoadableScenariosAndPrintsOneCommandEach) {
  const std::string out = testing::makeTemporaryDirectory("evaluate") + "/listed";
  const CommandResult r = vine("evaluate --count 3 --seed 5 --list-jobs --out " + out);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const std::vector<std::string> commands = lines(r.out);
  ASSERT_EQ(commands.size(), 3u) << r.out;
  EXPECT_NE(commands[2].find(" demo --lockstep --scenario " + out + "/scenarios/0003.yaml"), std::string::npos) << commands[2];
  EXPECT_NE(commands[2].find("--out " + out + "/runs/0003"), std::string::npos) << commands[2];
  for (const char* id : {"0001", "0002", "0003"}) {
    EXPECT_NO_THROW(sim::loadScenarioYaml(out + "/scenarios/" + id + ".yaml")) << id;
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/results.csv"));
  // The same seed gives the same scenario files.
  const std::string out2 = testing::makeTemporaryDirectory("evaluate") + "/listed";
  ASSERT_EQ(vine("evaluate --count 2 --seed 5 --list-jobs --out " + out2).exit_status, 0);
  EXPECT_EQ(testing::readFile(out + "/scenarios/0002.yaml"), testing::readFile(out2 + "/scenarios/0002.yaml"));
}

TEST(CliEvaluate, BadInputExitsTwoNamingTheProblemAndWritesNothing) {
  const std::string out = testing::makeTemporaryDirectory("evaluate") + "/bad";
  auto expectBad = [&](const std::string& args, const std::string& message) {
    const CommandResult r = vine("evaluate " + args + " --out " + out);
    EXPECT_EQ(r.exit_status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  };
  expectBad("--count 0", "--count");
  expectBad("--jobs -1", "--jobs");
  expectBad("--seed x", "--seed");
  expectBad("--scenarios /no/such/folder", "/no/such/folder");
  expectBad("--servo-config /no/such/servo.yaml", "/no/such/servo.yaml");
  expectBad("--timeout-s -1", "--timeout-s");
  const std::string broken = testing::makeTemporaryDirectory("evaluate_broken");
  testing::writeFile(broken + "/x.yaml", "name: x\nduration_s: [1]\n");
  expectBad("--scenarios " + broken, "x.yaml");
  const std::string empty = testing::makeTemporaryDirectory("evaluate_empty");
  expectBad("--scenarios " + empty, "no *.yaml scenario");
  expectBad("--family narrow", "--family: 'narrow' is neither a file nor a family of config/families/");
  const std::string families = testing::makeTemporaryDirectory("evaluate_families");
  testing::writeFile(families + "/f.yaml", "name: f\nbase_scenario: " + kSource +
                                               "/config/scenarios/fig19_grow_to_light.yaml\ncamera:\n  rate_hz: [60, 15]\n");
  expectBad("--family " + families + "/f.yaml", families + "/f.yaml:4: camera.rate_hz: must be [min, max]");
}

/// A small sweep of the wide family: the files a sweep writes, each run's classes and, for each
/// failure, a named cause (whether the runs succeed is the sweep's result, not this test's; a run past
/// 60 s is a failure named "timed out", which keeps the test short on a loaded machine).
TEST(CliEvaluate, WideFamilySweepWritesClassesAndNamesEveryFailure) {
  const std::string out = testing::makeTemporaryDirectory("evaluate") + "/wide";
  const CommandResult r = vine("evaluate --family wide --count 2 --seed 1 --jobs 2 --max-calibration-s 20 --timeout-s 60 "
                               "--out " + out);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  for (const char* id : {"0001", "0002"}) {
    const nlohmann::json classes = nlohmann::json::parse(testing::readFile(out + "/scenarios/" + id + ".classes.json"));
    EXPECT_EQ(classes["family"], "wide");
    for (const char* key : {"robot_length", "spam_layout", "camera", "resolution", "frame_rate", "noise", "lighting",
                            "base_pitch", "clutter"}) {
      EXPECT_TRUE(classes["classes"].contains(key)) << id << " has no class " << key;
    }
    EXPECT_TRUE(std::filesystem::exists(out + "/scenarios/files/" + std::string(id) + "_camera.yaml"));
    EXPECT_TRUE(std::filesystem::exists(out + "/runs/" + std::string(id) + "/run.json"));
  }
  const std::string summary = testing::readFile(out + "/summary.md");
  EXPECT_NE(summary.find("## Rates by class of run"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| camera: "), std::string::npos) << summary;
  EXPECT_EQ(lines(testing::readFile(out + "/results.csv")).size(), 3u);
  std::smatch successes;
  ASSERT_TRUE(std::regex_search(summary, successes, std::regex("\\| runs with every target reached \\| ([0-9]) of 2 \\|")))
      << summary;
  const std::size_t failed_section = summary.find("## Every failed run");
  int failures_listed = 0;
  for (const std::string& line : lines(failed_section == std::string::npos ? "" : summary.substr(failed_section))) {
    if (std::regex_search(line, std::regex("^\\| 000[12] \\| [a-z]"))) ++failures_listed;  // a named cause
  }
  EXPECT_EQ(failures_listed, 2 - std::stoi(successes[1])) << summary;
}

}  // namespace
}  // namespace vine
