// `vine evaluate`: the closed loop on many generated robots and scenes (or the user's own
// scenario files), each run as its own `vine demo --lockstep` process on a pool of cores
// (docs/evaluate.md). The sweep's logic is vine::experiments (evaluate.hpp); this is the CLI:
// options, progress, and the plots.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include "cli_support.hpp"
#include "vine/tools/evaluate_plots.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/demand.hpp"
#include "vine/experiments/evaluate.hpp"
#include "vine/io/csv.hpp"
#include "vine/number_text.hpp"

namespace vine::cli {
namespace {

struct EvaluateOptions {
  experiments::SweepOptions sweep;
  int jobs = 0;  // 0: every core
  bool resume = false;
  bool list_jobs = false;
  bool collect = false;
};

std::string durationText(double s) {
  const long total = std::lround(std::max(0.0, s));
  if (total >= 3600) return std::to_string(total / 3600) + " h " + std::to_string(total % 3600 / 60) + " min";
  if (total >= 60) return std::to_string(total / 60) + " min " + std::to_string(total % 60) + " s";
  return std::to_string(total) + " s";
}

/// "12/200 runs, 1 failed, 14 min 5 s left": the time left from the mean wall time per run
/// so far, divided over the pool.
std::string progressText(std::size_t done, std::size_t total, int failed, double elapsed_s) {
  std::string text = std::to_string(done) + "/" + std::to_string(total) + " runs, " + std::to_string(failed) + " failed";
  if (done > 0 && done < total) text += ", " + durationText(elapsed_s / done * (total - done)) + " left";
  return text;
}

/// results.csv, summary.md and the plots of `jobs` (of `total` in the sweep); a JSON line on stdout.
void writeResults(const EvaluateOptions& o, const std::vector<experiments::SweepJob>& jobs, std::size_t total,
                  double sweep_wall_s) {
  const std::vector<experiments::RunResult> results = experiments::collectResults(jobs);
  const std::string dir = o.sweep.out_dir;
  io::writeTextFileAtomically(dir + "/results.csv", experiments::resultsCsv(results));
  std::string title = o.sweep.scenarios_dir.empty()
                          ? "vine evaluate: " + std::to_string(total) + " scenarios of seed " + std::to_string(o.sweep.seed)
                          : "vine evaluate: the scenarios of " + o.sweep.scenarios_dir;
  if (jobs.size() < total) title += " (" + std::to_string(jobs.size()) + " runs finished)";
  io::writeTextFileAtomically(dir + "/summary.md", experiments::summaryMarkdown(results, title, sweep_wall_s));
  const std::vector<std::string> plots = tools::writeEvaluatePlots(results, dir);
  const experiments::SweepTotals t = experiments::sweepTotals(results);
  nlohmann::json causes = nlohmann::json::object();
  for (const auto& [cause, ids] : t.failures_by_cause) causes[cause] = ids.size();
  printJson({{"runs", t.runs},
             {"successes", t.successes},
             {"targets", t.targets},
             {"targets_reached", t.targets_reached},
             {"calibrations", t.calibrations},
             {"calibrations_accepted", t.calibrations_accepted},
             {"failures_by_cause", causes},
             {"sweep_wall_s", sweep_wall_s >= 0.0 ? nlohmann::json(sweep_wall_s) : nlohmann::json()},
             {"results", dir + "/results.csv"},
             {"summary", dir + "/summary.md"},
             {"plots", plots}});
}

void runEvaluate(EvaluateOptions o) {
  o.sweep.vine_executable = std::filesystem::canonical("/proc/self/exe").string();
  if (o.jobs < 0) throw InvalidInput("--jobs: must be >= 1 (0: one per core)");
  const int parallel = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  if (!o.resume && !o.list_jobs && !o.collect && std::filesystem::exists(o.sweep.out_dir + "/results.csv")) {
    throw InvalidInput("--out: '" + o.sweep.out_dir + "' holds a finished sweep; use --resume to add to it or another --out");
  }
  o.sweep.keep_existing_scenarios = o.resume || o.collect;
  const std::vector<experiments::SweepJob> all = experiments::prepareSweep(o.sweep);
  if (o.list_jobs) {
    for (const experiments::SweepJob& job : all) std::cout << experiments::shellCommandLine(job.process.argv) << "\n";
    std::cout << std::flush;
    return;
  }
  std::vector<experiments::SweepJob> pending, finished;
  for (const experiments::SweepJob& job : all) {
    const bool done = (o.resume || o.collect) && experiments::runFinished(job);
    (done ? finished : pending).push_back(job);
  }
  if (o.collect) {  // results of the finished runs only (a sweep still running, or run elsewhere)
    std::cerr << "vine evaluate: collecting " << finished.size() << " finished runs of " << all.size() << std::endl;
    writeResults(o, finished, all.size(), -1.0);
    return;
  }
  std::cerr << "vine evaluate: " << all.size() << " scenarios in " << o.sweep.out_dir << ", " << pending.size()
            << " to run on " << parallel << " processes" << std::endl;
  app::installStopSignals();
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  ProgressBar bar(pending.size(), stderrIsTerminal());
  int failed = 0;
  experiments::runSweep(pending, parallel, [&](std::size_t done, std::size_t total, const experiments::SweepJob& job,
                                               const experiments::ProcessOutcome& outcome) {
    const bool ok = outcome.kind == experiments::ProcessOutcome::Kind::kExited && outcome.exit_status == 0;
    failed += !ok;
    if (!stderrIsTerminal()) {
      std::cerr << "vine evaluate: run " << job.id << ": " << experiments::describeOutcome(outcome, job.process.timeout_s)
                << " (" << formatNumber(std::round(outcome.wall_s * 10) / 10) << " s); "
                << progressText(done, total, failed, elapsed()) << std::endl;
    }
    bar.update(done, progressText(done, total, failed, elapsed()));
  }, [] { return app::stopRequested(); });
  bar.finish();
  if (app::stopRequested()) {
    std::cerr << "vine evaluate: stopped; finished runs are kept (--resume continues)" << std::endl;
    throw CheckFailed();
  }
  writeResults(o, all, all.size(), o.resume ? -1.0 : elapsed());
}

}  // namespace

void addEvaluateCommands(CLI::App& app) {
  auto o = std::make_shared<EvaluateOptions>();
  CLI::App* evaluate = app.add_subcommand(
      "evaluate", "The closed loop on many robots and scenes: generates --count scenarios from --seed (a true robot "
                  "drawn around the model, start length, growth, spin, 1-3 reachable targets), runs each as its own "
                  "`vine demo --lockstep` process on --jobs cores, and writes results.csv, summary.md and plots "
                  "(docs/evaluate.md). Exit 0 when every run has a result, failures included");
  evaluate->add_option("--count", o->sweep.count, "Scenarios to generate")->capture_default_str();
  evaluate->add_option("--seed", o->sweep.seed, "Sweep seed: scenario i is the same for any --count")->capture_default_str();
  evaluate->add_option("--jobs", o->jobs, "Runs at a time (0: one per core)")->capture_default_str();
  evaluate->add_option("--out", o->sweep.out_dir, "Sweep folder (scenarios/, runs/, results.csv, summary.md, plots)")
      ->capture_default_str();
  evaluate->add_option("--scenarios", o->sweep.scenarios_dir, "Run every *.yaml scenario in this folder instead of generating");
  evaluate->add_option("--servo-config", o->sweep.servo_config, "Servo YAML for every run")->capture_default_str();
  evaluate->add_option("--base-scenario", o->sweep.base_scenario, "Generated scenarios take the model robot, physics, "
                                                                   "camera, base pose, scene planes and noise from this one")
      ->capture_default_str();
  evaluate->add_option("--timeout-s", o->sweep.timeout_s, "Wall-time limit per run (0: 120 s + 20 x (duration + "
                                                          "--max-calibration-s))")->capture_default_str();
  evaluate->add_option("--max-calibration-s", o->sweep.max_calibration_s, "Passed to each run")->capture_default_str();
  evaluate->add_flag("--resume", o->resume, "Keep the finished runs in --out (run.json or summary.json) and run the rest");
  evaluate->add_flag("--list-jobs", o->list_jobs, "Write the scenarios and print each run's command (one a line, for a "
                                                  "Slurm array or GNU parallel), then stop");
  evaluate->add_flag("--collect", o->collect, "Run nothing: results, summary and plots of the runs finished in --out so "
                                             "far (a sweep still running, or one run elsewhere from --list-jobs)");
  evaluate->callback([o] { runEvaluate(*o); });
}

}  // namespace vine::cli
