// The work of `vine report` as a library function (tools/report.hpp): its sections, and bad
// input found before anything runs or is written. tests/cli/report_cli_test.cpp runs the
// whole command (the same function) as a user would.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/run_command.hpp"
#include "vine/demand.hpp"
#include "vine/tools/report.hpp"

namespace vine::tools {
namespace {

const std::string kSource = VINE_SOURCE_DIR;

TEST(ReportSections, EmptyMeansAllInThePagesOrderAndAListPicksSome) {
  const std::vector<std::string>& all = reportSections();
  ASSERT_EQ(all.size(), 11u);  // with the contact runs
  EXPECT_EQ(all.front(), "workspace");
  EXPECT_EQ(all.back(), "laws");
  EXPECT_EQ(parseReportSections(""), std::set<std::string>(all.begin(), all.end()));
  EXPECT_EQ(parseReportSections("spin,step"), (std::set<std::string>{"step", "spin"}));
}

TEST(ReportSections, AnUnknownSectionIsBadInputNamingOnlyAndTheSections) {
  try {
    parseReportSections("step,stepp");
    FAIL() << "accepted an unknown section";
  } catch (const InvalidInput& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("--only: unknown section 'stepp'"), std::string::npos) << message;
    EXPECT_NE(message.find("workspace, jacobian, curvature"), std::string::npos) << message;
  }
}

TEST(WriteReport, ABadInputWritesNothing) {
  const std::string out = testing::makeTemporaryDirectory("report") + "/out";
  ReportOptions o;
  o.out_dir = out;
  o.only = "workspace";
  o.quick = true;
  o.config_dir = kSource + "/config";
  o.servo_config_path = kSource + "/config/no_such_servo.yaml";
  EXPECT_THROW(writeReport(o), InvalidInput);
  o.servo_config_path = kSource + "/config/servo.yaml";
  o.only = "bode,nonsense";
  EXPECT_THROW(writeReport(o), InvalidInput);
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace vine::tools
