// `vine evaluate`: the closed loop on many generated robots and scenes (or the user's own
// scenario files), each run as its own `vine demo --lockstep` process on a pool of cores
// (docs/evaluate.md): its options; the work is vine::tools' (tools/include/vine/tools/evaluate.hpp).
#include <iostream>
#include <memory>

#include "cli_support.hpp"
#include "vine/tools/evaluate.hpp"

namespace vine::cli {

void addEvaluateCommands(CLI::App& app) {
  auto o = std::make_shared<tools::EvaluateOptions>();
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
  evaluate->add_option("--family", o->sweep.family, "What generated scenarios draw from: a family file, or paper "
                                                     "(the paper's robot) or wide (robots, cameras, rooms, clutter) of "
                                                     "config/families/")
      ->capture_default_str();
  evaluate->add_option("--base-scenario", o->sweep.base_scenario, "Generated scenarios take the model robot, physics, "
                                                                   "camera, base pose, scene planes and noise from this "
                                                                   "one instead of the family's base_scenario");
  evaluate->add_option("--timeout-s", o->sweep.timeout_s, "Wall-time limit per run (0: 120 s + 20 x (duration + "
                                                          "--max-calibration-s))")->capture_default_str();
  evaluate->add_option("--max-calibration-s", o->sweep.max_calibration_s, "Passed to each run")->capture_default_str();
  evaluate->add_flag("--resume", o->resume, "Keep the finished runs in --out (run.json or summary.json) and run the rest");
  evaluate->add_flag("--list-jobs", o->list_jobs, "Write the scenarios and print each run's command (one a line, for a "
                                                  "Slurm array or GNU parallel), then stop");
  evaluate->add_flag("--collect", o->collect, "Run nothing: results, summary and plots of the runs finished in --out so "
                                             "far (a sweep still running, or one run elsewhere from --list-jobs)");
  evaluate->callback([o] {
    if (const auto totals = tools::runEvaluate(*o, std::cout)) printJson(*totals);
  });
}

}  // namespace vine::cli
