#pragma once
// `vine evaluate` (docs/evaluate.md): the closed loop on many robots and scenes.
// A sweep is a folder:
//   DIR/scenarios/NNNN.yaml, NNNN.truth.yaml   generated scenarios (with the model robot,
//                                               physics and camera files they refer to)
//   DIR/runs/NNNN/                              one run: `vine demo --lockstep` output
//                                               (summary.json, vine.lcmlog, plots), its
//                                               stdout.txt/stderr.txt and run.json (how
//                                               the process ended, its wall time)
//   DIR/jobs.txt                                the command of every run, one a line
//   DIR/results.csv, DIR/summary.md, DIR/*.png  the results
// The unit of work is one self-contained command (`vine demo --lockstep --scenario F --out
// DIR/runs/NNNN ...`), so the same runs can go to a Slurm array or GNU parallel; a run is
// finished when its folder holds run.json or summary.json, and `--resume` collects such
// folders without running them again.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vine/experiments/process_pool.hpp"
#include "vine/experiments/scenario_family.hpp"
#include "vine/experiments/scenario_generator.hpp"
#include "vine/servo/spin_estimator.hpp"

namespace vine::experiments {

struct SweepOptions {
  int count = 20;                 // scenarios to generate (ignored with scenarios_dir)
  std::uint64_t seed = 1;
  std::string out_dir = "out/evaluate";
  std::string scenarios_dir;      // set: run every *.yaml in it (sorted) instead
  std::string family = "paper";   // a family file, or a name of config_dir/families/ (scenario_family.hpp)
  std::string config_dir = "config";  // where the shipped families are
  std::string base_scenario;      // set: model, scene, camera from this instead of the family's
  std::string servo_config = "config/servo.yaml";
  std::string vine_executable;    // the `vine` tool that runs each scenario
  double timeout_s = 0.0;         // per run; 0: 120 s + 20 x (scenario duration + calibration limit)
  double max_calibration_s = 90.0;  // passed to every run (vine demo --max-calibration-s)
  bool keep_existing_scenarios = false;  // --resume, --collect: the folder's scenario files stand

  void validate() const;          // throws vine::InvalidInput naming the option
  /// The family the scenarios are drawn from (its file read strictly), base_scenario applied.
  ScenarioFamily loadFamily() const;
};

struct SweepJob {
  std::string id;                 // "0007" (generated) or the scenario file's stem
  std::string scenario_path;
  std::string run_dir;
  ProcessJob process;
};

/// Writes the generated scenarios (or checks the user's) and returns one job per scenario,
/// writing DIR/jobs.txt. Bad scenario files are reported (InvalidInput naming the file and
/// key) before anything runs.
std::vector<SweepJob> prepareSweep(const SweepOptions& options);

/// True when the job's folder holds a finished run (run.json or summary.json).
bool runFinished(const SweepJob& job);

/// Runs the jobs on `parallel` processes, writing each run's run.json as it ends;
/// `on_done(done, total, failed_so_far)` after each.
void runSweep(const std::vector<SweepJob>& jobs, int parallel,
              const std::function<void(std::size_t done, std::size_t total, const SweepJob&, const ProcessOutcome&)>& on_done,
              const std::function<bool()>& stop = {});

/// One target's result in a run.
struct TargetResult {
  std::string kind;               // "light" or "marker"
  double off_axis_start_deg = 0.0;  // from the true robot's camera axis at the start pose
  double distance_start_m = 0.0;  // from its tip at the start pose
  bool hidden = false;            // has a hidden interval
  bool reached = false;
  double time_s = -1.0;           // scenario time when first reached (-1: never)
  double closest_approach_m = -1.0;
  double overshoot_percent = -1.0;  // -1: never tracked
  int tracked_frames = -1;        // from the run's vine.lcmlog (-1: no log)
  int false_lock_frames = -1;     // of them, far from the truth (LoopMetrics)
};

/// One run: the scenario's factors, the outcome and the named cause of a failure.
struct RunResult {
  std::string id, scenario_path;
  std::vector<std::pair<std::string, double>> factors;  // scenarioFactors()
  FamilyClasses classes;          // the family's draws (scenarios/ID.classes.json), and derived ones
  std::string process;            // "exit status 0", "timed out after 300 s", ...
  double wall_s = -1.0;           // -1: unknown (a run made outside this sweep)
  bool has_summary = false;
  bool calibration_ok = false;
  std::string calibration_status;
  double calibration_s = 0.0;
  double beta_rms_error_deg = -1.0, beta_max_error_deg = -1.0;
  /// Each estimator's beta RMS on the same closed loop (servo::kSpinEstimatorNames; -1: unknown).
  std::array<double, servo::SpinEstimators::kCount> beta_rms_by_estimator_deg{-1.0, -1.0, -1.0};
  double max_pressure_kpa = 0.0;
  std::string final_servo_state;
  double target_lost_s = 0.0;
  std::vector<TargetResult> targets;
  std::uint64_t seed = 0;         // the scenario's own seed (noise)
  std::string cause;              // named cause of a failure ("near miss", ...); empty: success
  std::string cause_detail;       // which target, how close, the refusal's sentence, ...
  bool success() const { return cause.empty(); }
};

/// Every drawn factor that the scenario file itself shows: the true robot against the
/// model (ratios, angle offsets), start length, growth rate, spin, targets and effects.
std::vector<std::pair<std::string, double>> scenarioFactors(const sim::Scenario& scenario);

/// Reads each job's folder (scenario, run.json, summary.json, and the tracking of each target
/// from vine.lcmlog) into a result.
std::vector<RunResult> collectResults(const std::vector<SweepJob>& jobs);

/// results.csv: one row a run (seed/id, factors, per target reached/time/closest approach/
/// overshoot, calibration and its reason, beta RMS error, max pressure, cause).
std::string resultsCsv(const std::vector<RunResult>& results);

struct SweepTotals {
  int runs = 0, successes = 0;
  int targets = 0, targets_reached = 0;
  int calibrations = 0, calibrations_accepted = 0;  // over runs with a summary
  std::map<std::string, std::vector<std::string>> failures_by_cause;  // cause -> run ids
};
SweepTotals sweepTotals(const std::vector<RunResult>& results);

/// summary.md: the rates (with 95 % Wilson intervals), failures by named cause, and timings
/// (`sweep_wall_s` < 0: not shown).
std::string summaryMarkdown(const std::vector<RunResult>& results, const std::string& title, double sweep_wall_s);

}  // namespace vine::experiments
