// The sweep library of `vine evaluate` (experiments/evaluate.hpp, process_pool.hpp): the pool
// records how each process ended (exit status, signal, timeout) without stopping the sweep,
// and collected results name a cause for every failure, from the run folders' files.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "support/run_command.hpp"
#include "vine/experiments/evaluate.hpp"
#include <algorithm>
#include <csignal>

#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/sim/scenario_yaml.hpp"

namespace vine::experiments {
namespace {

const std::string kSource = VINE_SOURCE_DIR;

ProcessJob shell(const std::string& script, const std::string& dir, double timeout_s = 0.0) {
  return ProcessJob{{"/bin/sh", "-c", script}, dir + "/" + std::to_string(std::hash<std::string>{}(script)) + ".out", "", timeout_s};
}

TEST(ProcessPool, RecordsExitSignalAndTimeoutAndRunsEveryJob) {
  const std::string dir = testing::makeTemporaryDirectory("pool");
  const std::vector<ProcessJob> jobs = {shell("echo hello; exit 0", dir), shell("exit 3", dir),
                                        shell("kill -SEGV $$", dir), shell("exec sleep 30", dir, 0.3),
                                        shell("exit 0", dir)};
  std::vector<ProcessOutcome> outcomes(jobs.size());
  std::vector<int> calls(jobs.size(), 0);
  runProcessPool(jobs, 2, [&](std::size_t i, const ProcessOutcome& o) {
    outcomes[i] = o;
    ++calls[i];
  });
  for (int c : calls) EXPECT_EQ(c, 1);
  EXPECT_EQ(outcomes[0].kind, ProcessOutcome::Kind::kExited);
  EXPECT_EQ(outcomes[0].exit_status, 0);
  EXPECT_EQ(testing::readFile(jobs[0].stdout_path), "hello\n");
  EXPECT_EQ(outcomes[1].exit_status, 3);
  EXPECT_EQ(outcomes[2].kind, ProcessOutcome::Kind::kSignalled);
  EXPECT_EQ(outcomes[2].signal, SIGSEGV);
  EXPECT_NE(describeOutcome(outcomes[2], 0.0).find("signal 11"), std::string::npos);
  EXPECT_EQ(outcomes[3].kind, ProcessOutcome::Kind::kTimedOut);
  EXPECT_LT(outcomes[3].wall_s, 10.0);
  EXPECT_EQ(describeOutcome(outcomes[3], 0.3), "timed out after 0.3 s");
  EXPECT_EQ(outcomes[4].exit_status, 0);
}

TEST(ProcessPool, StopKillsTheRunningJobsAndReturns) {
  const std::string dir = testing::makeTemporaryDirectory("pool_stop");
  int done = 0, polls = 0;
  runProcessPool({shell("exec sleep 30", dir), shell("exec sleep 30", dir)}, 2,
                 [&](std::size_t, const ProcessOutcome&) { ++done; }, [&] { return ++polls > 5; });
  EXPECT_EQ(done, 0);
}

TEST(ProcessPool, CommandLinesQuoteForTheShell) {
  EXPECT_EQ(shellCommandLine({"/bin/vine", "demo", "--out", "a b", "it's"}), "/bin/vine demo --out 'a b' 'it'\\''s'");
}

/// A sweep folder with one generated scenario and a run folder written by hand.
struct FakeSweep {
  FakeSweep() {
    options.out_dir = testing::makeTemporaryDirectory("fake_sweep");
    options.count = 1;
    options.config_dir = kSource + "/config";
    options.servo_config = kSource + "/config/servo.yaml";
    options.vine_executable = "/bin/true";
    jobs = prepareSweep(options);
    std::filesystem::create_directories(jobs[0].run_dir);
  }
  void write(const std::string& name, const std::string& text) { testing::writeFile(jobs[0].run_dir + "/" + name, text); }
  RunResult result() { return collectResults(jobs).at(0); }
  SweepOptions options;
  std::vector<SweepJob> jobs;
};

std::string summaryJson(bool calibration_ok, const std::string& status, bool reached, double closest_m,
                        const std::string& final_state = "servoing") {
  const std::string target = std::string("{\"name\": \"target_1\", \"reached\": ") + (reached ? "true" : "false") +
                             ", \"time_s\": " + (reached ? "7.5" : "-1") + ", \"closest_approach_m\": " + std::to_string(closest_m) + "}";
  return "{\"targets\": [" + target + ", " + target + ", " + target + "], \"max_pressure_kpa\": 6.5, \"calibration_s\": 4.2, " +
         "\"calibration\": {\"ok\": " + (calibration_ok ? "true" : "false") + "}, \"loop\": {\"calibration_status\": \"" +
         status + "\", \"beta_rms_error_deg\": 2.5, \"final_servo_state\": \"" + final_state + "\", \"overshoot_percent\": [3.0]}}";
}

TEST(SweepResults, PrepareWritesAStandAloneScenarioAndTheJobsCommand) {
  FakeSweep sweep;
  EXPECT_NO_THROW(sim::loadScenarioYaml(sweep.jobs[0].scenario_path));
  EXPECT_EQ(sweep.jobs[0].id, "0001");
  const std::string jobs = testing::readFile(sweep.options.out_dir + "/jobs.txt");
  EXPECT_NE(jobs.find("/bin/true demo --lockstep --scenario " + sweep.jobs[0].scenario_path), std::string::npos) << jobs;
  EXPECT_NE(jobs.find("--out " + sweep.jobs[0].run_dir), std::string::npos) << jobs;
  EXPECT_FALSE(runFinished(sweep.jobs[0]));
}

TEST(SweepResults, EveryFailureHasANamedCause) {
  FakeSweep sweep;
  EXPECT_EQ(sweep.result().cause, "no summary");  // never run
  sweep.write("run.json", R"j({"kind": "timed_out", "process": "timed out after 300 s", "wall_s": 300.2})j");
  EXPECT_TRUE(runFinished(sweep.jobs[0]));
  EXPECT_EQ(sweep.result().cause, "timed out");
  EXPECT_EQ(sweep.result().wall_s, 300.2);
  sweep.write("run.json", R"j({"kind": "signalled", "signal": 11, "process": "killed by signal 11 (Segmentation fault)"})j");
  EXPECT_EQ(sweep.result().cause, "crashed");
  EXPECT_EQ(sweep.result().cause_detail, "killed by signal 11 (Segmentation fault)");
  sweep.write("run.json", R"j({"kind": "exited", "exit_status": 1, "process": "exit status 1", "wall_s": 20.0})j");
  sweep.write("summary.json", summaryJson(false, "an sPAM's response is below the feature noise", false, 0.3));
  EXPECT_EQ(sweep.result().cause, "calibration refused: an sPAM's response is below the feature noise");
  sweep.write("summary.json", summaryJson(false, "refused (failure code 3)", false, 0.3));  // the servo node's status
  EXPECT_EQ(sweep.result().cause, "calibration refused: an sPAM's response is below the feature noise (dead actuator or plant?)");
  EXPECT_EQ(sweep.result().cause_detail, "refused (failure code 3)");
  sweep.write("summary.json", summaryJson(true, "ok", false, 0.06));
  const RunResult near = sweep.result();
  EXPECT_EQ(near.cause, "near miss (within 2 reach radii)");
  EXPECT_NE(near.cause_detail.find("target 1: closest approach 6.0 cm"), std::string::npos) << near.cause_detail;
  sweep.write("summary.json", summaryJson(true, "ok", false, 0.3, "target lost"));
  EXPECT_EQ(sweep.result().cause, "missed, target lost at the end");
  sweep.write("summary.json", summaryJson(true, "ok", true, 0.01));
  const RunResult ok = sweep.result();
  EXPECT_TRUE(ok.success()) << ok.cause;
  EXPECT_EQ(ok.beta_rms_error_deg, 2.5);
  sweep.write("summary.json", "{not json");
  EXPECT_EQ(sweep.result().cause, "unreadable summary");
}

TEST(SweepResults, CsvHasOneRowARunAndSummaryCountsCauses) {
  FakeSweep sweep;
  sweep.write("run.json", R"j({"kind": "exited", "exit_status": 1, "process": "exit status 1", "wall_s": 20.0})j");
  sweep.write("summary.json", summaryJson(true, "ok", false, 0.06));
  const std::vector<RunResult> results = collectResults(sweep.jobs);
  const std::string csv = resultsCsv(results);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2);
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* column : {"id,scenario,seed,axial_stiffness_ratio", ",spam2_angle_offset_deg,", ",start_alpha,",
                             ",spin_rate_deg_per_s,", ",target1_reached,target1_time_s,target1_closest_approach_m,",
                             ",calibration_ok,calibration_status,", ",beta_rms_error_deg,", ",max_pressure_kpa,", ",cause,cause_detail"}) {
    EXPECT_NE(header.find(column), std::string::npos) << column << " not in " << header;
  }
  EXPECT_NE(csv.find("near miss (within 2 reach radii)"), std::string::npos);
  const std::string md = summaryMarkdown(results, "test", 12.0);
  EXPECT_NE(md.find("| near miss (within 2 reach radii) | 1 | 0001 |"), std::string::npos) << md;
  EXPECT_NE(md.find("start-up calibrations accepted (runs with a summary) | 1 of 1 | 100.0 %"), std::string::npos) << md;
}

// Each spin estimator's beta RMS on the same run (summary.json's loop) goes into its own
// results.csv column and into summary.md's table by class of run; a run from before these
// measures (no such key) leaves them empty and out of the table.
TEST(SweepResults, SpinEstimatorsSideBySideByClassOfRun) {
  FakeSweep sweep;
  sweep.write("run.json", R"j({"kind": "exited", "exit_status": 0, "process": "exit status 0", "wall_s": 20.0})j");
  std::string summary = summaryJson(true, "ok", true, 0.01);
  summary.insert(summary.find("\"beta_rms_error_deg\""),
                 R"j("beta_rms_error_deg_by_estimator": {"eq50": 2.25, "model_aided": 4.5, "bend_checked": 0.75}, )j");
  sweep.write("summary.json", summary);
  const std::vector<RunResult> results = collectResults(sweep.jobs);
  const std::array<double, 3> expected{2.25, 4.5, 0.75};
  EXPECT_EQ(results[0].beta_rms_by_estimator_deg, expected);
  // A successful run's row has no quoted commas: split at every comma.
  std::vector<std::vector<std::string>> rows;
  std::istringstream csv(resultsCsv(results));
  for (std::string line; std::getline(csv, line);) {
    rows.emplace_back();
    std::istringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) rows.back().push_back(field);
  }
  ASSERT_EQ(rows.size(), 2u);
  const auto column = [&](const std::string& name) {
    const auto at = std::find(rows[0].begin(), rows[0].end(), name);
    EXPECT_NE(at, rows[0].end()) << name;
    return at == rows[0].end() ? std::string() : rows[1].at(at - rows[0].begin());
  };
  EXPECT_EQ(column("beta_rms_eq50_deg"), "2.25");
  EXPECT_EQ(column("beta_rms_model_aided_deg"), "4.5");
  EXPECT_EQ(column("beta_rms_bend_checked_deg"), "0.75");
  const std::string md = summaryMarkdown(results, "test", 12.0);
  EXPECT_NE(md.find("| runs | n | eq50 | model_aided | bend_checked |"), std::string::npos) << md;
  EXPECT_NE(md.find("| all runs | 1 | 2.25 / 2.25 | 4.5 / 4.5 | 0.75 / 0.75 |"), std::string::npos) << md;
  double start_alpha = -1.0;
  for (const auto& [name, value] : results[0].factors) {
    if (name == "start_alpha") start_alpha = value;
  }
  const std::string in_class = start_alpha < 0.4 ? "| start alpha < 0.4 | 1 |" : "| start alpha >= 0.4 | 1 |";
  const std::string other_class = start_alpha < 0.4 ? "| start alpha >= 0.4 |" : "| start alpha < 0.4 |";
  EXPECT_NE(md.find(in_class), std::string::npos) << md;
  EXPECT_EQ(md.find(other_class), std::string::npos) << md;  // an empty class has no row

  sweep.write("summary.json", summaryJson(true, "ok", true, 0.01));  // no per-estimator measures
  const std::vector<RunResult> old = collectResults(sweep.jobs);
  EXPECT_EQ(old[0].beta_rms_by_estimator_deg[0], -1.0);
  EXPECT_EQ(summaryMarkdown(old, "test", 12.0).find("| all runs |"), std::string::npos);
}

}  // namespace
}  // namespace vine::experiments
