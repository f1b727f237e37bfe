#include "vine/experiments/evaluate.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <limits>
#include <regex>
#include <sstream>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/experiments/run_metrics.hpp"
#include "vine/nodes/recorded_run.hpp"
#include "vine/number_text.hpp"
#include "vine/sample_statistics.hpp"
#include "vine/servo/jacobian_calibration.hpp"
#include "vine/visp/camera_file.hpp"

namespace vine::experiments {
namespace {

namespace fs = std::filesystem;

// What each run records in its vine.lcmlog: the truth, the features and the calibration, to
// look into a run afterwards; its plots and summary.json are made from the whole recording.
// (VINE_SERVO_STATUS at the lockstep servo's 1 kHz alone is about 8 MB a run: left out.)
constexpr const char* kLoggedChannels = "VINE_SIM_TRUTH,VINE_JACOBIAN_CALIBRATION,VINE_FEATURE,VINE_DESIGNATION";

std::string supportDir(const SweepOptions& o) { return o.out_dir + "/scenarios/files"; }

std::string indexId(int index) {
  std::ostringstream id;
  id << std::setw(4) << std::setfill('0') << index;
  return id.str();
}

/// Copies `from` into the support folder as `name` (+ its extension when `keep_extension`).
std::string copySupportFile(const std::string& from, const std::string& dir, std::string name, bool keep_extension) {
  if (keep_extension) name += fs::path(from).extension().string();
  io::writeTextFileAtomically(dir + "/" + name, io::readTextFile(from));
  return name;
}

/// The drawn model robot, physics and camera of one scenario in files of its own; what was not
/// drawn keeps the base scenario's copy.
ScenarioFileNames supportFilesOf(const GeneratedScenario& g, const std::string& dir, const std::string& id,
                                 ScenarioFileNames files) {
  if (g.drew_model_robot) {
    files.robot_file = "files/" + id + "_model.yaml";
    io::writeTextFileAtomically(dir + "/" + id + "_model.yaml", io::robotYamlText(g.scenario.robot));
    files.physics_file = "files/" + id + "_physics.yaml";
    io::writeTextFileAtomically(dir + "/" + id + "_physics.yaml", sim::physicsYamlText(g.scenario.physics));
  }
  if (g.drew_camera) {
    files.camera_file = "files/" + id + "_camera.yaml";
    io::writeTextFileAtomically(dir + "/" + id + "_camera.yaml",
                                visp::cameraYamlText(g.scenario.camera, "Drawn by vine evaluate for scenario " + id));
  }
  files.truth_file = "files/" + id + "_truth.yaml";
  io::writeTextFileAtomically(dir + "/" + id + "_truth.yaml", io::robotYamlText(g.scenario.truth));
  return files;
}

std::string classesPath(const std::string& scenario_path) {
  return (fs::path(scenario_path).parent_path() / (fs::path(scenario_path).stem().string() + ".classes.json")).string();
}

/// Generates scenarios 1..count of the seed into DIR/scenarios (their robot, physics and
/// camera files in DIR/scenarios/files, so the folder stands alone), and beside each the
/// classes its family drew (ID.classes.json).
std::vector<std::string> writeGeneratedScenarios(const SweepOptions& o) {
  const ScenarioFamily family = o.loadFamily();
  const sim::Scenario base = sim::loadScenarioYaml(family.base_scenario);
  const std::string base_text = io::readTextFile(family.base_scenario);
  const std::string dir = supportDir(o);
  fs::create_directories(dir);
  ScenarioFileNames files;
  files.robot_file = "files/" + copySupportFile(base.robot_path, dir, "model_robot", true);
  files.physics_file = "files/" + copySupportFile(base.physics_path, dir, "physics", true);
  files.camera_file = "files/" + copySupportFile(base.camera_path, dir, "camera", true);
  std::vector<std::string> paths;
  for (int index = 1; index <= o.count; ++index) {
    const std::string id = indexId(index);
    const std::string path = o.out_dir + "/scenarios/" + id + ".yaml";
    if (o.keep_existing_scenarios && fs::exists(path)) {
      paths.push_back(path);
      continue;
    }
    const GeneratedScenario g = generateScenario(base, family, o.seed, index);
    io::writeTextFileAtomically(path, generatedScenarioYaml(g, base_text, supportFilesOf(g, dir, id, files)));
    nlohmann::json classes = nlohmann::json::object();
    for (const auto& [key, label] : g.classes) classes[key] = label;
    io::writeTextFileAtomically(classesPath(path), nlohmann::json{{"family", family.name}, {"classes", classes}}.dump(2) + "\n");
    paths.push_back(path);
  }
  return paths;
}

/// The user's scenarios: every *.yaml directly in the folder, sorted, each loaded (bad input
/// is reported now, naming file, line and key).
std::vector<std::string> userScenarios(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InvalidInput("--scenarios: '" + dir + "' is not a folder");
  std::vector<std::string> paths;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") paths.push_back(e.path().string());
  }
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) throw InvalidInput("--scenarios: '" + dir + "' holds no *.yaml scenario file");
  for (const std::string& p : paths) sim::loadScenarioYaml(p);
  return paths;
}

double defaultTimeoutS(const SweepOptions& o, const sim::Scenario& s) {
  return o.timeout_s > 0.0 ? o.timeout_s : 120.0 + 20.0 * (s.duration_s + o.max_calibration_s);
}

std::string absolute(const std::string& path) { return fs::absolute(path).lexically_normal().string(); }

SweepJob makeJob(const SweepOptions& o, const std::string& id, const std::string& scenario_path) {
  SweepJob job;
  job.id = id;
  job.scenario_path = scenario_path;
  job.run_dir = o.out_dir + "/runs/" + id;
  // Absolute paths: the command runs from any folder (a Slurm node's, GNU parallel's).
  job.process.argv = {o.vine_executable, "demo", "--lockstep", "--scenario", absolute(scenario_path), "--servo-config",
                      absolute(o.servo_config), "--max-calibration-s", formatNumber(o.max_calibration_s),
                      "--log-channels", kLoggedChannels, "--out", absolute(job.run_dir)};
  job.process.stdout_path = job.run_dir + "/stdout.txt";
  job.process.stderr_path = job.run_dir + "/stderr.txt";
  job.process.timeout_s = defaultTimeoutS(o, sim::loadScenarioYaml(scenario_path));
  return job;
}

nlohmann::json readJson(const std::string& path) {
  try {
    return nlohmann::json::parse(io::readTextFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInput(path + ": not JSON: " + e.what());
  }
}

std::string firstLine(const std::string& text, bool last) {
  std::istringstream in(text);
  std::string line, kept;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    kept = line;
    if (!last) break;
  }
  return kept;
}

std::string fileLine(const std::string& path, bool last) {
  return fs::exists(path) ? firstLine(io::readTextFile(path), last) : "";
}

double angleDifferenceDeg(double a_rad, double b_rad) {
  return std::remainder(a_rad - b_rad, 2.0 * kPi) * kDegPerRad;
}

std::vector<TargetResult> targetFactors(const sim::Scenario& s) {
  TrueRobotShape shape(s);
  const TipPose start = shape.tipPose(s.growth.initial_alpha, Pressures::Zero());
  std::vector<TargetResult> targets;
  for (const sim::TargetSpec& t : s.targets) {
    TargetResult r;
    r.kind = t.kind == sim::TargetKind::kLight ? "light" : t.kind == sim::TargetKind::kMarker ? "marker" : "point";
    r.off_axis_start_deg = offAxisDeg(start, t.position_m);
    r.distance_start_m = (t.position_m - start.p_BaseTip_Base).norm();
    r.hidden = !t.hidden_intervals.empty();
    targets.push_back(r);
  }
  return targets;
}

double jsonNumber(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

/// The summary.json of `vine demo` into the result (targets, calibration, loop measures).
void readSummary(const nlohmann::json& j, RunResult& r) {
  r.has_summary = true;
  r.max_pressure_kpa = jsonNumber(j, "max_pressure_kpa", 0.0);
  r.calibration_s = jsonNumber(j, "calibration_s", 0.0);
  if (j.contains("calibration")) r.calibration_ok = j["calibration"].value("ok", false);
  const nlohmann::json loop = j.value("loop", nlohmann::json::object());
  r.calibration_status = loop.value("calibration_status", std::string());
  r.beta_rms_error_deg = jsonNumber(loop, "beta_rms_error_deg", -1.0);
  r.beta_max_error_deg = jsonNumber(loop, "beta_max_error_deg", -1.0);
  const nlohmann::json by_estimator = loop.value("beta_rms_error_deg_by_estimator", nlohmann::json::object());
  for (int k = 0; k < servo::SpinEstimators::kCount; ++k) {
    r.beta_rms_by_estimator_deg[k] = jsonNumber(by_estimator, servo::kSpinEstimatorNames[k], -1.0);
  }
  r.final_servo_state = loop.value("final_servo_state", std::string());
  r.target_lost_s = jsonNumber(loop, "target_lost_s", 0.0);
  const nlohmann::json targets = j.value("targets", nlohmann::json::array());
  const nlohmann::json overshoot = loop.value("overshoot_percent", nlohmann::json::array());
  for (std::size_t k = 0; k < r.targets.size() && k < targets.size(); ++k) {
    TargetResult& t = r.targets[k];
    t.reached = targets[k].value("reached", false);
    t.time_s = jsonNumber(targets[k], "time_s", -1.0);
    t.closest_approach_m = jsonNumber(targets[k], "closest_approach_m", -1.0);
    if (k < overshoot.size() && overshoot[k].is_number()) t.overshoot_percent = overshoot[k].get<double>();
  }
}

/// How well the tracker followed each target, from the run's log (truth and features).
void readTracking(const std::string& log_path, const sim::Scenario& scenario, RunResult& r) {
  const LoopMetrics m = loopMetrics(nodes::readLcmLog(log_path), scenario);
  for (std::size_t k = 0; k < r.targets.size() && k < m.tracked_frames.size(); ++k) {
    r.targets[k].tracked_frames = m.tracked_frames[k];
    r.targets[k].false_lock_frames = m.false_lock_frames[k];
  }
}

std::string centimetres(double m) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << 100.0 * m << " cm";
  return out.str();
}

/// The calibrator's sentence for a status that carries only its code ("refused (failure
/// code 3)", as the servo node publishes it): calibrationFailureText; other statuses as they are.
std::string refusalSentence(const std::string& status) {
  std::smatch code;
  if (!std::regex_search(status, code, std::regex("failure code ([0-9]+)"))) return status;
  const int value = std::stoi(code[1]);
  if (value <= 0 || value > static_cast<int>(servo::CalibrationFailure::kNotPositivelySpanning)) return status;
  return servo::calibrationFailureText(static_cast<servo::CalibrationFailure>(value));
}

/// The named cause of a failed run: how the process ended, then the calibration, then the
/// first target missed (later targets were never designated).
void nameCause(const SweepJob& job, const nlohmann::json& run, RunResult& r) {
  const std::string kind = run.value("kind", std::string());
  const std::string stderr_path = job.process.stderr_path;
  if (kind == "timed_out") {
    r.cause = "timed out";
    r.cause_detail = r.process;
  } else if (kind == "signalled") {
    r.cause = "crashed";
    r.cause_detail = r.process;
  } else if (kind == "not_started") {
    r.cause = "not started";
    r.cause_detail = r.process;
  } else if (kind == "exited" && run.value("exit_status", 0) == 2) {
    r.cause = "bad input";
    r.cause_detail = fileLine(stderr_path, false);
  } else if (!r.has_summary) {
    r.cause = "no summary";
    r.cause_detail = (r.process.empty() ? std::string("not run") : r.process) + ": " + fileLine(stderr_path, true);
  } else if (!r.calibration_ok) {
    const bool refused = !r.calibration_status.empty() && r.calibration_status != "ok";
    r.cause = refused ? "calibration refused: " + refusalSentence(r.calibration_status) : "calibration did not finish";
    r.cause_detail = r.calibration_status;
  } else {
    for (std::size_t k = 0; k < r.targets.size(); ++k) {
      const TargetResult& t = r.targets[k];
      if (t.reached) continue;
      r.cause_detail = "target " + std::to_string(k + 1) + ": closest approach " + centimetres(t.closest_approach_m) +
                       ", servo " + r.final_servo_state + " at the end";
      break;
    }
  }
}

/// Misses by what the run shows: the tracker never reported the target or mostly followed
/// something else, the servo ended with its target lost, the tip came within two reach
/// radii, or it stayed farther.
std::string missCause(const RunResult& r, const sim::Scenario& s) {
  for (std::size_t k = 0; k < r.targets.size(); ++k) {
    if (r.targets[k].reached) continue;
    if (r.targets[k].tracked_frames == 0) return "tracker never acquired the target";
    if (r.targets[k].tracked_frames > 0 && 2 * r.targets[k].false_lock_frames > r.targets[k].tracked_frames) {
      return "tracker followed something else (false lock)";
    }
    if (r.final_servo_state == "target lost" || r.final_servo_state == "searching") return "missed, target lost at the end";
    if (r.targets[k].closest_approach_m >= 0.0 && r.targets[k].closest_approach_m < 2.0 * s.targets[k].reach_radius_m) {
      return "near miss (within 2 reach radii)";
    }
    return "missed (farther than 2 reach radii)";
  }
  return "";
}

double wilsonBound(int successes, int n, double sign) {
  if (n == 0) return 0.0;
  const double z = 1.96, p = static_cast<double>(successes) / n;
  const double centre = p + z * z / (2.0 * n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n));
  return (centre + sign * half) / (1.0 + z * z / n);
}

std::string percent(double fraction) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << 100.0 * fraction << " %";
  return out.str();
}

std::string rateRow(const std::string& name, int successes, int n) {
  std::ostringstream out;
  out << "| " << name << " | " << successes << " of " << n << " | "
      << (n > 0 ? percent(static_cast<double>(successes) / n) : "-") << " | "
      << (n > 0 ? percent(wilsonBound(successes, n, -1.0)) + " - " + percent(wilsonBound(successes, n, 1.0)) : "-")
      << " |\n";
  return out.str();
}

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return quoted + "\"";
}

std::string csvNumber(double v, bool unknown_below_zero = false) {
  if (!std::isfinite(v) || (unknown_below_zero && v < 0.0)) return "";
  return formatNumber(v);
}

double factorOf(const RunResult& r, const std::string& name) {
  for (const auto& [factor, value] : r.factors) {
    if (factor == name) return value;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::string rounded2(double v) { return formatNumber(std::round(v * 100) / 100); }

/// The classes a family drew for the scenario (ID.classes.json beside it; none for a user's
/// scenario or a family without blocks).
FamilyClasses classesOf(const std::string& scenario_path) {
  FamilyClasses classes;
  const std::string path = classesPath(scenario_path);
  if (!fs::exists(path)) return classes;
  const nlohmann::json j = readJson(path);
  if (!j.contains("classes") || !j["classes"].is_object()) throw InvalidInput(path + ": classes: must be an object");
  for (const auto& [key, label] : j["classes"].items()) {
    if (!label.is_string()) throw InvalidInput(path + ": classes." + key + ": must be a string");
    classes.push_back({key, label.get<std::string>()});
  }
  return classes;
}

/// Targets reached, runs with every target reached and calibrations accepted, by each class
/// the family drew (one table a class, its labels sorted), with 95 % Wilson intervals.
std::string classRatesSection(const std::vector<RunResult>& results) {
  std::map<std::string, std::map<std::string, std::vector<const RunResult*>>> by_class;
  for (const RunResult& r : results) {
    for (const auto& [key, label] : r.classes) by_class[key][label].push_back(&r);
  }
  if (by_class.empty()) return "";
  std::ostringstream out;
  out << "\n## Rates by class of run\n\n"
      << "| class | runs | targets reached | rate (95 % Wilson) | runs all reached | calibrations accepted |\n"
      << "|---|---|---|---|---|---|\n";
  for (const auto& [key, labels] : by_class) {
    for (const auto& [label, runs] : labels) {
      std::vector<RunResult> members;
      for (const RunResult* r : runs) members.push_back(*r);
      const SweepTotals t = sweepTotals(members);
      const double rate = t.targets > 0 ? static_cast<double>(t.targets_reached) / t.targets : 0.0;
      out << "| " << key << ": " << label << " | " << t.runs << " | " << t.targets_reached << " of " << t.targets << " | "
          << (t.targets > 0 ? percent(rate) + " (" + percent(wilsonBound(t.targets_reached, t.targets, -1.0)) + " - " +
                                  percent(wilsonBound(t.targets_reached, t.targets, 1.0)) + ")"
                            : std::string("-"))
          << " | " << t.successes << " | " << t.calibrations_accepted << " of " << t.calibrations << " |\n";
    }
  }
  return out.str();
}

/// Every failed run with its named cause, what it shows and its classes.
std::string failedRunsSection(const std::vector<RunResult>& results) {
  std::ostringstream out;
  bool any = false;
  for (const RunResult& r : results) {
    if (r.success()) continue;
    if (!any) out << "\n## Every failed run\n\n| run | cause | detail | classes |\n|---|---|---|---|\n";
    any = true;
    std::string classes;
    for (const auto& [key, label] : r.classes) classes += (classes.empty() ? "" : ", ") + key + " " + label;
    std::string detail = r.cause_detail;
    std::replace(detail.begin(), detail.end(), '|', '/');
    out << "| " << r.id << " | " << r.cause << " | " << detail << " | " << classes << " |\n";
  }
  return out.str();
}

/// Every spin estimator's beta RMS on the same closed loops (VINE_SPIN_ESTIMATES), by class
/// of run: mean and median per estimator, so that the estimator to use on a robot like
/// these is read off one sweep (the bar: no worse than the better of Eq. 50 and
/// model-aided, per class).
std::string spinEstimatorSection(const std::vector<RunResult>& results) {
  struct RunClass {
    std::string name;
    std::function<bool(const RunResult&)> member;
  };
  const std::vector<RunClass> classes = {
      {"all runs", [](const RunResult&) { return true; }},
      {"start alpha < 0.4", [](const RunResult& r) { return factorOf(r, "start_alpha") < 0.4; }},
      {"start alpha >= 0.4", [](const RunResult& r) { return factorOf(r, "start_alpha") >= 0.4; }},
      {"spin < 3 deg/s", [](const RunResult& r) { return factorOf(r, "spin_speed_deg_per_s") < 3.0; }},
      {"spin >= 3 deg/s", [](const RunResult& r) { return factorOf(r, "spin_speed_deg_per_s") >= 3.0; }}};
  std::string table =
      "\n## Spin estimators on the same runs\n\n"
      "beta RMS error per run [deg], mean / median, each estimator on the same closed loop (the loop steers "
      "with servo.yaml's spin.estimator; the others run beside it on the same IMU samples).\n\n| runs | n";
  std::string rule = "|---|---";
  for (const char* name : servo::kSpinEstimatorNames) {
    table += std::string(" | ") + name;
    rule += "|---";
  }
  table += " |\n" + rule + "|\n";
  for (const RunClass& c : classes) {
    std::array<std::vector<double>, servo::SpinEstimators::kCount> rms;
    for (const RunResult& r : results) {
      const auto& by = r.beta_rms_by_estimator_deg;
      if (!c.member(r) || std::any_of(by.begin(), by.end(), [](double v) { return v < 0.0; })) continue;
      for (int k = 0; k < servo::SpinEstimators::kCount; ++k) rms[k].push_back(by[k]);
    }
    if (rms[0].empty()) continue;
    table += "| " + c.name + " | " + std::to_string(rms[0].size());
    for (const auto& v : rms) table += " | " + rounded2(meanOf(v)) + " / " + rounded2(medianOf(v));
    table += " |\n";
  }
  return table;
}

}  // namespace

void SweepOptions::validate() const {
  if (scenarios_dir.empty() && count < 1) throw InvalidInput("--count: must be >= 1");
  if (out_dir.empty()) throw InvalidInput("--out: must not be empty");
  if (!(std::isfinite(timeout_s) && timeout_s >= 0.0)) throw InvalidInput("--timeout-s: must be >= 0 (0: automatic)");
  if (!(std::isfinite(max_calibration_s) && max_calibration_s > 0.0)) throw InvalidInput("--max-calibration-s: must be > 0");
  if (vine_executable.empty()) throw InvalidInput("the vine executable is unknown");
  if (!fs::is_regular_file(servo_config)) throw InvalidInput("--servo-config: '" + servo_config + "' is not a file");
}

ScenarioFamily SweepOptions::loadFamily() const {
  ScenarioFamily loaded = loadScenarioFamily(familyPath(family, config_dir));
  if (!base_scenario.empty()) loaded.base_scenario = base_scenario;
  return loaded;
}

std::vector<SweepJob> prepareSweep(const SweepOptions& o) {
  o.validate();
  // Every input is checked before anything is written.
  std::vector<std::string> user_paths;
  if (o.scenarios_dir.empty()) {
    sim::loadScenarioYaml(o.loadFamily().base_scenario);
  } else {
    user_paths = userScenarios(o.scenarios_dir);
  }
  fs::create_directories(o.out_dir + "/runs");
  std::vector<SweepJob> jobs;
  if (o.scenarios_dir.empty()) {
    int index = 1;
    for (const std::string& path : writeGeneratedScenarios(o)) jobs.push_back(makeJob(o, indexId(index++), path));
  } else {
    for (const std::string& path : user_paths) jobs.push_back(makeJob(o, fs::path(path).stem().string(), path));
  }
  std::string lines;
  for (const SweepJob& j : jobs) lines += shellCommandLine(j.process.argv) + "\n";
  io::writeTextFileAtomically(o.out_dir + "/jobs.txt", lines);
  return jobs;
}

bool runFinished(const SweepJob& job) {
  return fs::exists(job.run_dir + "/run.json") || fs::exists(job.run_dir + "/summary.json");
}

void runSweep(const std::vector<SweepJob>& jobs, int parallel,
              const std::function<void(std::size_t, std::size_t, const SweepJob&, const ProcessOutcome&)>& on_done,
              const std::function<bool()>& stop) {
  std::vector<ProcessJob> processes;
  for (const SweepJob& j : jobs) {
    fs::remove_all(j.run_dir);  // a run starts from an empty folder: no stale summary
    fs::create_directories(j.run_dir);
    processes.push_back(j.process);
  }
  std::size_t done = 0;
  runProcessPool(processes, parallel, [&](std::size_t i, const ProcessOutcome& o) {
    static const char* kKinds[] = {"exited", "signalled", "timed_out", "not_started"};
    const nlohmann::json run = {{"kind", kKinds[static_cast<int>(o.kind)]},
                                {"exit_status", o.exit_status},
                                {"signal", o.signal},
                                {"process", describeOutcome(o, jobs[i].process.timeout_s)},
                                {"wall_s", o.wall_s},
                                {"timeout_s", jobs[i].process.timeout_s},
                                {"command", shellCommandLine(jobs[i].process.argv)}};
    io::writeTextFileAtomically(jobs[i].run_dir + "/run.json", run.dump(2) + "\n");
    on_done(++done, jobs.size(), jobs[i], o);
  }, stop);
}

std::vector<std::pair<std::string, double>> scenarioFactors(const sim::Scenario& s) {
  const RobotParameters& model = s.robot;
  const RobotParameters& truth = s.truth;
  std::vector<std::pair<std::string, double>> f = {
      {"axial_stiffness_ratio", truth.backbone.axial_stiffness_n_per_m / model.backbone.axial_stiffness_n_per_m},
      {"bending_stiffness_ratio", truth.backbone.bending_stiffness_nm_per_rad / model.backbone.bending_stiffness_nm_per_rad},
      {"equilibrium_length_ratio", truth.backbone.equilibrium_length_m / model.backbone.equilibrium_length_m}};
  for (int i = 0; i < kNumSpams; ++i) {
    const std::string spam = "spam" + std::to_string(i + 1);
    f.push_back({spam + "_stiffness_ratio", truth.spams[i].stiffness_per_kpa_n_per_m / model.spams[i].stiffness_per_kpa_n_per_m});
    f.push_back({spam + "_angle_offset_deg", angleDifferenceDeg(truth.spams[i].angle_rad, model.spams[i].angle_rad)});
    f.push_back({spam + "_length_ratio", truth.spams[i].equilibrium_length_m / model.spams[i].equilibrium_length_m});
  }
  int lights = 0, hidden = 0;
  for (const sim::TargetSpec& t : s.targets) {
    lights += t.kind == sim::TargetKind::kLight;
    hidden += !t.hidden_intervals.empty();
  }
  const std::vector<TargetResult> targets = targetFactors(s);
  f.insert(f.end(), {{"start_alpha", s.growth.initial_alpha},
                     {"growth_rate_per_s", s.growth.rate_per_s},
                     {"spin_rate_deg_per_s", s.spin.rate_deg_per_s},
                     {"spin_speed_deg_per_s", std::abs(s.spin.rate_deg_per_s)},
                     {"spin_random_walk_deg_per_sqrt_s", s.spin.random_walk_deg_per_sqrt_s},
                     {"targets", static_cast<double>(s.targets.size())},
                     {"lights", static_cast<double>(lights)},
                     {"hidden_targets", static_cast<double>(hidden)},
                     {"first_target_off_axis_deg", targets.empty() ? 0.0 : targets.front().off_axis_start_deg},
                     {"first_target_distance_m", targets.empty() ? 0.0 : targets.front().distance_start_m},
                     {"duration_s", s.duration_s},
                     {"gravity", s.effects.gravity ? 1.0 : 0.0},
                     {"tip_mass", s.effects.tip_mass ? 1.0 : 0.0},
                     {"saturation", s.effects.spam_saturation ? 1.0 : 0.0},
                     {"hysteresis", s.effects.hysteresis ? 1.0 : 0.0}});
  return f;
}

std::vector<RunResult> collectResults(const std::vector<SweepJob>& jobs) {
  std::vector<RunResult> results;
  for (const SweepJob& job : jobs) {
    RunResult& r = results.emplace_back();
    r.id = job.id;
    r.scenario_path = job.scenario_path;
    const sim::Scenario scenario = sim::loadScenarioYaml(job.scenario_path);
    r.seed = scenario.seed;
    r.factors = scenarioFactors(scenario);
    r.classes = classesOf(job.scenario_path);
    r.targets = targetFactors(scenario);
    nlohmann::json run = nlohmann::json::object();
    if (fs::exists(job.run_dir + "/run.json")) {
      run = readJson(job.run_dir + "/run.json");
      r.process = run.value("process", std::string());
      r.wall_s = jsonNumber(run, "wall_s", -1.0);
    }
    const std::string summary_path = job.run_dir + "/summary.json";
    if (fs::exists(summary_path)) {
      try {
        readSummary(readJson(summary_path), r);
      } catch (const InvalidInput& e) {
        r.has_summary = false;
        r.cause = "unreadable summary";
        r.cause_detail = e.what();
        continue;
      }
    }
    const std::string log_path = job.run_dir + "/vine.lcmlog";
    if (r.has_summary && fs::exists(log_path)) readTracking(log_path, scenario, r);
    nameCause(job, run, r);
    if (r.cause.empty()) r.cause = missCause(r, scenario);
  }
  return results;
}

std::string resultsCsv(const std::vector<RunResult>& results) {
  std::size_t max_targets = 0;
  for (const RunResult& r : results) max_targets = std::max(max_targets, r.targets.size());
  std::string out = "id,scenario,seed";
  if (!results.empty()) {
    for (const auto& [name, value] : results.front().factors) out += "," + name;
  }
  for (std::size_t k = 1; k <= max_targets; ++k) {
    const std::string t = ",target" + std::to_string(k) + "_";
    for (const char* c : {"kind", "off_axis_start_deg", "distance_start_m", "hidden", "reached", "time_s",
                          "closest_approach_m", "overshoot_percent", "tracked_frames", "false_lock_frames"}) {
      out += t + c;
    }
  }
  out += ",calibration_ok,calibration_status,calibration_s,beta_rms_error_deg,beta_max_error_deg";
  for (const char* name : servo::kSpinEstimatorNames) out += std::string(",beta_rms_") + name + "_deg";
  out += ",max_pressure_kpa,"
         "final_servo_state,target_lost_s,process,wall_s,success,cause,cause_detail\n";
  for (const RunResult& r : results) {
    out += csvField(r.id) + "," + csvField(r.scenario_path) + "," + std::to_string(r.seed);
    for (const auto& [name, value] : r.factors) out += "," + csvNumber(value);
    for (std::size_t k = 0; k < max_targets; ++k) {
      if (k >= r.targets.size()) {
        out += std::string(10, ',');
        continue;
      }
      const TargetResult& t = r.targets[k];
      const bool known = r.has_summary;
      out += "," + t.kind + "," + csvNumber(t.off_axis_start_deg) + "," + csvNumber(t.distance_start_m) + "," +
             (t.hidden ? "1" : "0") + "," + (known ? (t.reached ? "1" : "0") : "") + "," + csvNumber(t.time_s, true) +
             "," + csvNumber(t.closest_approach_m, true) + "," + csvNumber(t.overshoot_percent, true) + "," +
             csvNumber(t.tracked_frames, true) + "," + csvNumber(t.false_lock_frames, true);
    }
    out += "," + std::string(r.has_summary ? (r.calibration_ok ? "1" : "0") : "") + "," + csvField(r.calibration_status) +
           "," + (r.has_summary ? csvNumber(r.calibration_s) : "") + "," + csvNumber(r.beta_rms_error_deg, true) + "," +
           csvNumber(r.beta_max_error_deg, true);
    for (double rms : r.beta_rms_by_estimator_deg) out += "," + csvNumber(rms, true);
    out += "," + (r.has_summary ? csvNumber(r.max_pressure_kpa) : "") + "," +
           csvField(r.final_servo_state) + "," + (r.has_summary ? csvNumber(r.target_lost_s) : "") + "," +
           csvField(r.process) + "," + csvNumber(r.wall_s, true) + "," + (r.success() ? "1" : "0") + "," +
           csvField(r.cause) + "," + csvField(r.cause_detail) + "\n";
  }
  return out;
}

SweepTotals sweepTotals(const std::vector<RunResult>& results) {
  SweepTotals t;
  for (const RunResult& r : results) {
    ++t.runs;
    t.successes += r.success();
    t.targets += static_cast<int>(r.targets.size());
    for (const TargetResult& target : r.targets) t.targets_reached += target.reached;
    if (r.has_summary) {
      ++t.calibrations;
      t.calibrations_accepted += r.calibration_ok;
    }
    if (!r.success()) t.failures_by_cause[r.cause].push_back(r.id);
  }
  return t;
}

std::string summaryMarkdown(const std::vector<RunResult>& results, const std::string& title, double sweep_wall_s) {
  const SweepTotals t = sweepTotals(results);
  std::ostringstream out;
  out << "# " << title << "\n\n"
      << "| measure | count | rate | 95 % interval (Wilson) |\n|---|---|---|---|\n"
      << rateRow("targets reached", t.targets_reached, t.targets)
      << rateRow("runs with every target reached", t.successes, t.runs)
      << rateRow("start-up calibrations accepted (runs with a summary)", t.calibrations_accepted, t.calibrations)
      << "\n## Failures by cause\n\n";
  if (t.failures_by_cause.empty()) out << "None.\n";
  if (!t.failures_by_cause.empty()) out << "| cause | runs | run ids |\n|---|---|---|\n";
  for (const auto& [cause, ids] : t.failures_by_cause) {
    out << "| " << cause << " | " << ids.size() << " | ";
    for (std::size_t i = 0; i < ids.size() && i < 12; ++i) out << (i ? ", " : "") << ids[i];
    out << (ids.size() > 12 ? ", ..." : "") << " |\n";
  }
  std::vector<double> walls, betas;
  for (const RunResult& r : results) {
    if (r.wall_s >= 0.0) walls.push_back(r.wall_s);
    if (r.beta_rms_error_deg >= 0.0) betas.push_back(r.beta_rms_error_deg);
  }
  std::sort(walls.begin(), walls.end());
  std::sort(betas.begin(), betas.end());
  out << "\n## Timing and spin\n\n";
  if (!walls.empty()) {
    double total = 0.0;
    for (double w : walls) total += w;
    out << "- wall time per run: median " << formatNumber(std::round(walls[walls.size() / 2] * 10) / 10) << " s, mean "
        << formatNumber(std::round(total / walls.size() * 10) / 10) << " s, max "
        << formatNumber(std::round(walls.back() * 10) / 10) << " s (" << walls.size() << " runs)\n";
  }
  if (sweep_wall_s >= 0.0) out << "- this sweep: " << formatNumber(std::round(sweep_wall_s)) << " s of wall time\n";
  if (!betas.empty()) {
    out << "- closed-loop beta RMS error per run: median " << formatNumber(std::round(betas[betas.size() / 2] * 100) / 100)
        << " deg, worst " << formatNumber(std::round(betas.back() * 100) / 100) << " deg\n";
  }
  out << classRatesSection(results) << failedRunsSection(results);
  out << spinEstimatorSection(results);
  out << "\nOne row a run in results.csv; each run's folder is runs/ID (rerun: the command in jobs.txt).\n";
  return out.str();
}

}  // namespace vine::experiments
