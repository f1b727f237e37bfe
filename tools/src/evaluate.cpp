#include "vine/tools/evaluate.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <thread>

#include "vine/app/process_loop.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/number_text.hpp"
#include "vine/tools/command_outcome.hpp"
#include "vine/tools/evaluate_plots.hpp"
#include "vine/tools/progress_bar.hpp"

namespace vine::tools {
namespace {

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
nlohmann::json writeResults(const EvaluateOptions& o, const std::vector<experiments::SweepJob>& jobs, std::size_t total,
                  double sweep_wall_s) {
  const std::vector<experiments::RunResult> results = experiments::collectResults(jobs);
  const std::string dir = o.sweep.out_dir;
  io::writeTextFileAtomically(dir + "/results.csv", experiments::resultsCsv(results));
  std::string title = o.sweep.scenarios_dir.empty()
                          ? "vine evaluate: " + std::to_string(total) + " scenarios of seed " + std::to_string(o.sweep.seed)
                          : "vine evaluate: the scenarios of " + o.sweep.scenarios_dir;
  if (jobs.size() < total) title += " (" + std::to_string(jobs.size()) + " runs finished)";
  io::writeTextFileAtomically(dir + "/summary.md", experiments::summaryMarkdown(results, title, sweep_wall_s));
  const std::vector<std::string> plots = writeEvaluatePlots(results, dir);
  const experiments::SweepTotals t = experiments::sweepTotals(results);
  nlohmann::json causes = nlohmann::json::object();
  for (const auto& [cause, ids] : t.failures_by_cause) causes[cause] = ids.size();
  return {{"runs", t.runs},
             {"successes", t.successes},
             {"targets", t.targets},
             {"targets_reached", t.targets_reached},
             {"calibrations", t.calibrations},
             {"calibrations_accepted", t.calibrations_accepted},
             {"failures_by_cause", causes},
             {"sweep_wall_s", sweep_wall_s >= 0.0 ? nlohmann::json(sweep_wall_s) : nlohmann::json()},
             {"results", dir + "/results.csv"},
             {"summary", dir + "/summary.md"},
             {"plots", plots}};
}

}  // namespace

std::optional<nlohmann::json> runEvaluate(EvaluateOptions o, std::ostream& job_lines) {
  o.sweep.vine_executable = std::filesystem::canonical("/proc/self/exe").string();
  if (o.jobs < 0) throw InvalidInput("--jobs: must be >= 1 (0: one per core)");
  const int parallel = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  if (!o.resume && !o.list_jobs && !o.collect && std::filesystem::exists(o.sweep.out_dir + "/results.csv")) {
    throw InvalidInput("--out: '" + o.sweep.out_dir + "' holds a finished sweep; use --resume to add to it or another --out");
  }
  o.sweep.keep_existing_scenarios = o.resume || o.collect;
  const std::vector<experiments::SweepJob> all = experiments::prepareSweep(o.sweep);
  if (o.list_jobs) {
    for (const experiments::SweepJob& job : all) job_lines << experiments::shellCommandLine(job.process.argv) << "\n";
    job_lines << std::flush;
    return std::nullopt;
  }
  std::vector<experiments::SweepJob> pending, finished;
  for (const experiments::SweepJob& job : all) {
    const bool done = (o.resume || o.collect) && experiments::runFinished(job);
    (done ? finished : pending).push_back(job);
  }
  if (o.collect) {  // results of the finished runs only (a sweep still running, or run elsewhere)
    std::cerr << "vine evaluate: collecting " << finished.size() << " finished runs of " << all.size() << std::endl;
    return writeResults(o, finished, all.size(), -1.0);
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
  return writeResults(o, all, all.size(), o.resume ? -1.0 : elapsed());
}


}  // namespace vine::tools
