// The work of `vine demo`, `op`, `kinematics fk | curvature`, `replay`, `plot --csv` and
// `imu align` as library functions (vine/tools/*.hpp) called directly, the way the CLI calls
// them: what they compute, and that bad input is refused before anything is sent or written.
// tests/cli/ runs the same functions through the `vine` executable as a user would.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "support/run_command.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/bus/message_bus.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/process_configs.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/nodes/imu_node.hpp"
#include "vine/tools/command_outcome.hpp"
#include "vine/tools/demo.hpp"
#include "vine/tools/demo_monitor.hpp"
#include "vine/tools/imu_align.hpp"
#include "vine/tools/kinematics_commands.hpp"
#include "vine/tools/operator_commands.hpp"
#include "vine/tools/plot_log.hpp"
#include "vine/tools/replay.hpp"

namespace vine::tools {
namespace {

const std::string kSource = VINE_SOURCE_DIR;
const std::string kRobot = kSource + "/config/robot.yaml";
const std::string kFig19Log = kSource + "/data/logs/fig19_grow_to_light.lcmlog";

// ---- kinematics ----

TEST(KinematicsCommands, TheStreamAnswersEveryRowAsTheBatchDoesAndNamesABadRowsLine) {
  const KinematicsModel model(io::loadRobotYaml(kRobot));
  const std::string dir = testing::makeTemporaryDirectory("tools_fk");
  const std::string rows = "alpha,p1_kpa,p2_kpa,p3_kpa\n0.8,3,1,0.5\n\n1,0,0,0\n0.5,13.8,0,2\n";
  testing::writeFile(dir + "/in.csv", rows);
  forwardKinematicsBatch(model, LimitPolicy::kEnforce, dir + "/in.csv", dir + "/batch.csv");
  std::istringstream in(rows);
  std::ostringstream out;
  forwardKinematicsStream(model, LimitPolicy::kEnforce, in, out);
  EXPECT_EQ(out.str(), testing::readFile(dir + "/batch.csv"));

  std::istringstream bad("alpha,p1_kpa,p2_kpa,p3_kpa\n1,0,0,0\n\n1,0,99,0\n");
  std::ostringstream answered;
  try {
    forwardKinematicsStream(model, LimitPolicy::kEnforce, bad, answered);
    FAIL() << "a pressure past the limit was answered";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("stdin:4: ", 0), 0u) << e.what();  // its line, blank lines counted
  }
  const std::string answered_text = answered.str();
  EXPECT_EQ(std::count(answered_text.begin(), answered_text.end(), '\n'), 2) << "the header and the good row";
}

TEST(KinematicsCommands, TheCurvatureTableFollowsEq52AndRefusesABadSpam) {
  const KinematicsModel model(io::loadRobotYaml(kRobot));
  const nlohmann::json table = curvatureTableJson(model, 2, 5);
  ASSERT_EQ(table.at("samples").size(), 5u);
  const double k1 = table.at("k1_per_m_kpa"), k2 = table.at("k2_per_kpa");
  for (const nlohmann::json& s : table.at("samples")) {
    const double p = s.at("pressure_kpa");
    EXPECT_NEAR(s.at("curvature_per_m").get<double>(), k1 * p / (k2 * p + 1.0), 1e-12);  // Eq. 52
  }
  EXPECT_DOUBLE_EQ(table.at("samples").back().at("pressure_kpa").get<double>(), model.robot().limits.max_pressure_kpa);
  EXPECT_THROW(curvatureTableJson(model, 4, 5), InvalidInput);
  EXPECT_THROW(curvatureTableJson(model, 1, 1), InvalidInput);
}

// ---- the multi-process demo's supervisor ----

// A refused start-up calibration that the servo tries again at once is waited for: the run
// ends the scenario's duration after the retry's result, not after the first refusal (under
// load both of two multi-process demos' first attempts were refused and the run ended 17 s
// later, during the retry, with the robot never steered).
TEST(DemoMonitor, WaitsForARetriedCalibrationAndEndsAfterItsResult) {
  using Clock = DemoMonitor::Clock;
  const auto s = [](double seconds) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds)); };
  const auto result = [](bus::MessageBus& bus, bool ok, std::int64_t utime) {
    vine_lcm::jacobian_calibration_t c{};
    c.utime = utime;
    c.ok = ok;
    c.status = ok ? "ok" : "refused";
    bus::publish(bus, bus::channels::kJacobianCalibration, c);
  };
  const auto status = [](bus::MessageBus& bus, std::int8_t state, std::int64_t utime) {
    vine_lcm::servo_status_t m{};
    m.utime = utime;
    m.state = state;
    bus::publish(bus, bus::channels::kServoStatus, m);
  };
  for (const bool retried : {false, true}) {
    bus::InMemoryBus bus;
    DemoMonitor monitor(bus, /*duration_s=*/17.0, /*max_calibration_s=*/90.0);
    bus::publish(bus, bus::channels::kSimTruth, vine_lcm::sim_truth_t{});
    status(bus, vine_lcm::servo_status_t::STATE_CALIBRATING, 1'000'000);  // before the refusal: not a retry
    result(bus, false, 2'000'000);
    status(bus, vine_lcm::servo_status_t::STATE_CALIBRATION_FAILED, 2'000'000);
    if (retried) status(bus, vine_lcm::servo_status_t::STATE_CALIBRATING, 2'033'000);
    monitor.poll();
    const Clock::time_point now = Clock::now();
    EXPECT_FALSE(monitor.finished(now + s(16.0)));
    EXPECT_EQ(monitor.finished(now + s(18.0)), !retried) << (retried ? "ended during the retry" : "waited without a retry");
    if (!retried) continue;
    EXPECT_TRUE(monitor.finished(now + s(91.0))) << "a retry is given max_calibration_s, as the first attempt";
    result(bus, true, 40'000'000);
    monitor.poll();
    const Clock::time_point accepted = Clock::now();
    EXPECT_FALSE(monitor.finished(accepted + s(16.0)));
    EXPECT_TRUE(monitor.finished(accepted + s(18.0)));
  }
}

// ---- the operator's commands ----

struct OperatorRig {
  bus::InMemoryBus bus;
  std::vector<nlohmann::json> reports;
  std::map<std::string, int> published;
  OperatorCommands op{bus, [this](const nlohmann::json& r) { reports.push_back(r); }};
  OperatorRig() {
    bus.subscribeAll([this](const std::string& channel, const std::uint8_t*, std::size_t) { ++published[channel]; });
  }
};

TEST(OperatorCommands, TheVentIsRepeatedUntilAStateShowsItAndReportsTheTimeItTook) {
  OperatorRig rig;
  int vents_seen = 0;
  // A valve controller that shows the emergency from its second vent on (the first is "lost").
  bus::Subscription<vine_lcm::emergency_vent_t> valves(rig.bus, bus::channels::kEmergencyVent, [&](const vine_lcm::emergency_vent_t& v) {
    if (++vents_seen < 2 || v.reset) return;
    vine_lcm::pressure_state_t s{};
    s.utime = app::wallClockUtime();
    s.watchdog = vine_lcm::pressure_state_t::WATCHDOG_EMERGENCY;
    bus::publish(rig.bus, bus::channels::kPressureState, s);
  });
  EXPECT_TRUE(rig.op.vent({false, 500.0}));
  ASSERT_EQ(rig.reports.size(), 1u);
  EXPECT_EQ(rig.reports[0].at("sent").get<int>(), 2);
  EXPECT_TRUE(rig.reports[0].at("confirmed").get<bool>());
  EXPECT_GE(rig.reports[0].at("confirmed_after_ms").get<double>(), 40.0) << "the second send is 50 ms after the first";
}

TEST(OperatorCommands, AnUnconfirmedVentIsAFailureAfterItsTimeout) {
  OperatorRig rig;
  EXPECT_FALSE(rig.op.vent({false, 120.0}));
  EXPECT_EQ(rig.published[bus::channels::kEmergencyVent], 3) << "at 0, 50 and 100 ms";
  EXPECT_FALSE(rig.reports.at(0).at("confirmed").get<bool>());
}

TEST(OperatorCommands, BadValuesAreRefusedAndNothingIsSent) {
  OperatorRig rig;
  EXPECT_THROW(rig.op.grow({std::nan(""), 0.0, 0.0}), InvalidInput);
  EXPECT_THROW(rig.op.grow({-0.1, 0.0, 0.0}), InvalidInput);
  EXPECT_THROW(rig.op.grow({0.01, std::numeric_limits<double>::infinity(), 0.0}), InvalidInput);
  EXPECT_THROW(rig.op.vent({false, 0.0}), InvalidInput);
  EXPECT_THROW(rig.op.designateObject(-1), InvalidInput);
  EXPECT_THROW(rig.op.manual({true, 0.1, 0.0, -1.0}), InvalidInput);
  EXPECT_TRUE(rig.published.empty());
  EXPECT_TRUE(rig.reports.empty());
}

TEST(OperatorCommands, GrowingForADurationStopsAgainAndAStopByAnotherSenderIsAFailure) {
  OperatorRig rig;
  EXPECT_TRUE(rig.op.grow({0.02, 0.05, 0.0}));
  ASSERT_EQ(rig.reports.size(), 2u);
  EXPECT_EQ(rig.reports[0].at("grow").at("rate_per_s").get<double>(), 0.02);
  EXPECT_EQ(rig.reports[1].at("grow").at("rate_per_s").get<double>(), 0.0);

  bus::Subscription<vine_lcm::growth_command_t> watchdog(rig.bus, bus::channels::kGrowthCommand, [&](const vine_lcm::growth_command_t& g) {
    if (g.rate_per_s == 0.0 || g.sequence == 1) return;
    vine_lcm::growth_command_t stop{};
    stop.sequence = 1;  // the valves' watchdog: a rate-0 command of another sender
    bus::publish(rig.bus, bus::channels::kGrowthCommand, stop);
  });
  EXPECT_FALSE(rig.op.grow({0.02, 5.0, 0.0})) << "the watchdog's stop ends the growth early";
  EXPECT_EQ(rig.reports.back().at("grow").at("rate_per_s").get<double>(), 0.0) << "and growth is stopped again";
}

// ---- replay, plot --csv, imu align, demo ----

TEST(ReplayCommand, TheShippedFig19LogReplaysToItsRecordedCommands) {
  ReplayOptions o;
  o.log_path = kFig19Log;
  o.servo_config_path = kSource + "/config/servo.yaml";
  o.robot_path = kRobot;
  o.camera_path = kSource + "/config/cameras/tip_fisheye_170.yaml";
  o.compare = true;
  o.output_path = testing::makeTemporaryDirectory("tools_replay") + "/commands.csv";
  const ReplayRun run = runReplay(o);
  EXPECT_FALSE(run.divergence) << run.divergence->describe();
  EXPECT_FALSE(run.defect);
  EXPECT_GT(run.report.at("commands").get<int>(), 100);
  EXPECT_EQ(run.report.at("commands"), run.report.at("recorded_commands"));
  const io::NumericTable csv = io::readNumericCsv(o.output_path, {"utime", "sequence", "answered_frame_utime", "p1_kpa",
                                                                  "p2_kpa", "p3_kpa", "main_tube_kpa"});
  EXPECT_EQ(csv.rows(), run.report.at("commands").get<std::size_t>());
}

TEST(PlotCommand, AChannelAsCsvHasARowPerMessageAndAnUnknownChannelIsRefused) {
  PlotOptions o;
  o.log_path = kFig19Log;
  o.csv_channel = "VINE_SERVO_STATUS";
  o.output_path = testing::makeTemporaryDirectory("tools_plot_csv") + "/status.csv";
  const nlohmann::json report = runPlot(o);
  EXPECT_GT(report.at("rows").get<int>(), 100);
  EXPECT_EQ(report.at("dropped").get<int>(), 0);
  const std::string text = testing::readFile(o.output_path);
  EXPECT_EQ(text.rfind("utime,", 0), 0u) << text.substr(0, 80);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), report.at("rows").get<int>() + 1);
  o.csv_channel = "NO_SUCH_CHANNEL";
  EXPECT_THROW(runPlot(o), InvalidInput);
}

TEST(ImuAlignCommand, TheRotationIsRecoveredAndWrittenBesideTheOtherLines) {
  const std::string dir = testing::makeTemporaryDirectory("tools_imu_align");
  nodes::ImuNodeOptions truth;
  truth.R_CameraImu_rpy_deg = Eigen::Vector3d(4.0, -7.0, 30.0);
  const Eigen::Matrix3d R = truth.R_CameraImu();
  std::string poses = "imu_gx,imu_gy,imu_gz,camera_gx,camera_gy,camera_gz\n";
  for (const Eigen::Vector3d g_imu : {Eigen::Vector3d(0, 0, -9.8), Eigen::Vector3d(9.8, 0, 0), Eigen::Vector3d(0, 6.9, -6.9)}) {
    const Eigen::Vector3d g_camera = R * g_imu;
    poses += std::to_string(g_imu[0]) + "," + std::to_string(g_imu[1]) + "," + std::to_string(g_imu[2]) + "," +
             std::to_string(g_camera[0]) + "," + std::to_string(g_camera[1]) + "," + std::to_string(g_camera[2]) + "\n";
  }
  testing::writeFile(dir + "/poses.csv", poses);
  const std::string config = testing::readFile(kSource + "/config/imu.yaml");
  testing::writeFile(dir + "/imu.yaml", config);
  const nlohmann::json report = alignImu({dir + "/poses.csv", dir + "/imu.yaml", ""});
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(report.at("R_CameraImu_rpy_deg")[k].get<double>(), truth.R_CameraImu_rpy_deg[k], 1e-3);
  const Eigen::Vector3d written_rpy_deg = io::loadImuConfig(dir + "/imu.yaml").imu.R_CameraImu_rpy_deg;
  EXPECT_LT((written_rpy_deg - truth.R_CameraImu_rpy_deg).norm(), 1e-3) << "read back by vine-imu's loader";
  const std::string updated = testing::readFile(dir + "/imu.yaml");
  EXPECT_NE(updated.find("publish_rate_hz: 100"), std::string::npos) << "the other lines are kept";

  testing::writeFile(dir + "/broken.yaml", "backend: [\n");
  EXPECT_THROW(alignImu({dir + "/poses.csv", dir + "/broken.yaml", ""}), InvalidInput);
  EXPECT_EQ(testing::readFile(dir + "/broken.yaml"), "backend: [\n") << "a bad config is not touched";
}

TEST(DemoCommand, ALossyBusOutsideLockstepIsRefusedBeforeAnythingStarts) {
  DemoOptions o;
  o.out_dir = testing::makeTemporaryDirectory("tools_demo") + "/out";
  o.scenario_path = kSource + "/config/scenarios/fig19_grow_to_light.yaml";
  o.loss.drop_fraction = 0.2;
  EXPECT_THROW(runDemo(o), InvalidInput);
  EXPECT_FALSE(std::filesystem::exists(o.out_dir));
  o.lockstep = true;
  o.servo_rate_hz = 300.0;  // not a divisor of the 1 kHz tick
  o.servo_config_path = kSource + "/config/servo.yaml";
  EXPECT_THROW(runDemo(o), InvalidInput);
  EXPECT_FALSE(std::filesystem::exists(o.out_dir));
}

}  // namespace
}  // namespace vine::tools
