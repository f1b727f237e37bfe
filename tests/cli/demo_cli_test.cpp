// `vine demo` (multi-process) and `vine op` on bad input, as a user runs them: exit status 2,
// one message naming the file and key (or option), nothing started, nothing written.
#include <gtest/gtest.h>

#include <algorithm>

#include "support/run_command.hpp"

namespace vine {
namespace {

using testing::CommandResult;

const std::string kSource = VINE_SOURCE_DIR;

CommandResult vine(const std::string& args) { return testing::runCommand("cd " + kSource + " && " VINE_CLI " " + args); }

void expectBadInput(const CommandResult& r, const std::string& message_part) {
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_NE(r.err.find(message_part), std::string::npos) << "stderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

std::string launchFile(const std::string& text) {
  const std::string path = testing::makeTemporaryDirectory("launch") + "/launch.yaml";
  testing::writeFile(path, text);
  return path;
}

TEST(CliDemo, BadLaunchFileNamesFileAndKeyAndWritesNothing) {
  const std::string out = testing::makeTemporaryDirectory("demo") + "/out";
  const std::string launch = launchFile("processes:\n  - {name: sim, command: [vine-sim], restart: sometimes}\n");
  expectBadInput(vine("demo --launch " + launch + " --out " + out), "launch.yaml:2");
  EXPECT_FALSE(testing::fileExists(out));
  const std::string no_servo = launchFile("processes:\n  - {name: sim, command: [vine-sim]}\n");
  expectBadInput(vine("demo --launch " + no_servo + " --out " + out), "no process named 'servo'");
  EXPECT_FALSE(testing::fileExists(out));
}

TEST(CliDemo, BadScenarioIsBadInputBeforeAnythingStarts) {
  const std::string out = testing::makeTemporaryDirectory("demo") + "/out";
  expectBadInput(vine("demo --scenario no_such_scenario.yaml --out " + out), "no_such_scenario.yaml");
  EXPECT_FALSE(testing::fileExists(out));
}

TEST(CliOp, BadInputNamesTheOption) {
  expectBadInput(vine("op grow --rate -0.1 --lcm-url memq://"), "--rate must be >= 0");
  expectBadInput(vine("op grow --rate 0.1 --duration -1 --lcm-url memq://"), "--duration must be >= 0");
  expectBadInput(vine("op designate --lcm-url memq://"), "exactly one of --pixel");
  expectBadInput(vine("op designate --pixel 1 --lcm-url memq://"), "--pixel: expected a pixel U,V");
  expectBadInput(vine("op designate --pixel 1,2 --target-id 3 --lcm-url memq://"), "excludes");
  // Non-finite numbers are bad input in every comma list (nothing is sent: the option is parsed
  // before the bus opens; tests/system/operator_test.py counts the messages on a real bus).
  expectBadInput(vine("op designate --pixel nan,1 --lcm-url memq://"), "--pixel: u 'nan' is not a finite number");
  expectBadInput(vine("op designate --pixel 1,inf --lcm-url memq://"), "--pixel: v 'inf' is not a finite number");
  expectBadInput(vine("op manual --heading-rate 0.1,-nan --lcm-url memq://"), "--heading-rate: y '-nan' is not a finite number");
  expectBadInput(vine("op manual --lcm-url memq://"), "exactly one of --heading-rate");
  expectBadInput(vine("op manual --heading-rate 0.1 --lcm-url memq://"), "--heading-rate: expected a heading rate X,Y");
  expectBadInput(vine("op manual --heading-rate 0.1,0 --duration -2 --lcm-url memq://"), "--duration must be >= 0");
}

TEST(CliOp, PublishesAndReportsWhatItSent) {
  // memq: stays in the process, so no valve controller confirms the vent: it is sent, reported
  // and repeated, and the command exits 1 because nothing confirmed it within 500 ms.
  const CommandResult r = vine("op vent --lcm-url memq://");
  EXPECT_EQ(r.exit_status, 1) << r.err;
  EXPECT_NE(r.out.find("\"channel\":\"VINE_EMERGENCY_VENT\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"reset\":false"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"confirmed\":false"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("NOT confirmed"), std::string::npos) << r.err;
  const CommandResult g = vine("op grow --rate 0.05 --lcm-url memq://");
  ASSERT_EQ(g.exit_status, 0) << g.err;
  EXPECT_NE(g.out.find("\"channel\":\"VINE_GROWTH_CMD\""), std::string::npos) << g.out;
  const CommandResult m = vine("op manual --heading-rate 0.05,-0.02 --duration 0.2 --lcm-url memq://");
  ASSERT_EQ(m.exit_status, 0) << m.err;
  EXPECT_NE(m.out.find("\"channel\":\"VINE_MANUAL\""), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("\"heading_rate_xy\":[0.05,-0.02]"), std::string::npos) << m.out;
  EXPECT_GE(std::count(m.out.begin(), m.out.end(), '\n'), 3) << "repeated while held: " << m.out;
}

}  // namespace
}  // namespace vine
