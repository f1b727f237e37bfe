// The work of `vine report` (report.hpp). The experiments are vine::experiments (shared with
// the tests); this file runs the selected sections, times them and writes the page.
#include "vine/tools/report.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "vine/curvature_fit.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/sim/scenario_yaml.hpp"
#include "vine/io/servo_yaml.hpp"
#include "vine/plot/figure.hpp"
#include "vine/tools/progress_bar.hpp"
#include "vine/tools/report_figures.hpp"
#include "vine/tools/run_plots.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine_lcm/sim_body_t.hpp"
#include "vine/tools/workspace_output.hpp"
#include "vine/workspace.hpp"

namespace vine::tools {
namespace {

const std::vector<std::string>& kSections = reportSections();

// ---- the laws compared (Sec. IV-C/D and the length-aware option of Sec. IV-B) ----

struct Law {
  std::string key, label;
  servo::RateSolver solver;
  bool length_aware;
};
const std::vector<Law> kLaws = {
    {"paper", "paper (Eq. 44, bounded; fixed gains)", servo::RateSolver::kBoundedLeastSquares, false},
    {"eq42", "clipped pseudo-inverse (Eq. 42)", servo::RateSolver::kClippedPseudoInverse, false},
    {"length_aware", "Eq. 44 with length-aware gains", servo::RateSolver::kBoundedLeastSquares, true}};

struct ClosedLoopScenario {
  std::string section, file, title;
};
const std::vector<ClosedLoopScenario> kClosedLoop = {
    {"step", "fig17_step_15deg.yaml", "Fig. 17 step response"},
    {"light", "fig19_grow_to_light.yaml", "Fig. 19 growing to a light"},
    {"obstacle", "fig20_obstacle_waypoint.yaml", "Fig. 20 obstacle passed by a waypoint"}};

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "never";
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

nlohmann::json finiteOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// The report under construction: JSON, Markdown, progress and the cache of closed-loop runs.
class Report {
 public:
  Report(const ReportOptions& o, std::set<std::string> sections)
      : o_(o), sections_(std::move(sections)), servo_base_path_(o.servo_config_path) {}

  bool selected(const std::string& section) const { return sections_.count(section) > 0; }
  std::string config(const std::string& relative) const { return o_.config_dir + "/" + relative; }
  /// `coarse`: with --quick, coarser physics ticks (open-loop runs only: the valve
  /// controller's 500 Hz loop needs the 1 ms tick).
  sim::Scenario scenario(const std::string& file, bool coarse = true) const {
    sim::Scenario s = sim::loadScenarioYaml(config("scenarios/" + file));
    if (o_.quick && coarse) {
      s.physics_step_us = 2000;
      s.shape_period_us = 10000;
    }
    return s;
  }
  bool quick() const { return o_.quick; }
  std::string png(const std::string& name) {
    figures_.push_back(name);
    return o_.out_dir + "/" + name;
  }

  void startProgress(std::uint64_t total) { progress_ = std::make_unique<ProgressBar>(total, o_.progress); }
  void advance() { progress_->update(++done_); }

  void section(const std::string& key, const std::string& heading, nlohmann::json json, const std::string& markdown) {
    json_[key] = std::move(json);
    markdown_ += "## " + heading + "\n\n" + markdown + "\n";
  }

  const std::string& servoBasePath() const { return servo_base_path_; }

  const experiments::ClosedLoopRun& closedLoop(const ClosedLoopScenario& c, const Law& law) {
    const std::string key = c.file + "/" + law.key;
    auto it = runs_.find(key);
    if (it != runs_.end()) return it->second;
    sim::Scenario s = scenario(c.file, false);
    nodes::LockstepOptions options;
    options.servo = io::loadServoYaml(servo_base_path_, s.robot);
    options.servo.law.solver = law.solver;
    options.servo.gains.length_aware = law.length_aware;
    options.record = false;
    const experiments::ClosedLoopRun& run = runs_.emplace(key, experiments::runClosedLoop(s, options)).first->second;
    advance();
    return run;
  }

  /// The scenario's run with every message but the camera's recorded (the body's shape).
  const experiments::ClosedLoopRun& recordedRun(const std::string& file) {
    const std::string key = file + "/recorded";
    auto it = runs_.find(key);
    if (it != runs_.end()) return it->second;
    sim::Scenario s = scenario(file, false);
    nodes::LockstepOptions options;
    options.servo = io::loadServoYaml(servo_base_path_, s.robot);
    options.record = true;
    const experiments::ClosedLoopRun& run = runs_.emplace(key, experiments::runClosedLoop(s, options)).first->second;
    advance();
    return run;
  }

  void finish(double wall_s) {
    progress_->finish();
    json_["wall_s"] = wall_s;
    json_["quick"] = o_.quick;
    json_["sections"] = std::vector<std::string>(sections_.begin(), sections_.end());
    json_["figures"] = figures_;
    const std::string head = "# Vine: the paper's experiments in the simulator\n\n"
                             "Generated by `vine report" + std::string(o_.quick ? " --quick" : "") +
                             "` in " + fixed(wall_s, 1) + " s (wall). The simulator's true robot "
                             "(config/robots/truth_42cm.yaml, gravity, tip mass) differs from the "
                             "controller's model (config/robot.yaml), as a real robot would. Every "
                             "number is also in `report.json`; docs/report.md explains each section.\n\n";
    io::writeTextFileAtomically(o_.out_dir + "/report.json", json_.dump(2) + "\n");
    io::writeTextFileAtomically(o_.out_dir + "/report.md", head + markdown_);
  }

  std::map<std::string, double> section_wall_s;

 private:
  ReportOptions o_;
  std::set<std::string> sections_;
  std::string servo_base_path_;
  nlohmann::json json_ = nlohmann::json::object();
  std::string markdown_;
  std::vector<std::string> figures_;
  std::map<std::string, experiments::ClosedLoopRun> runs_;
  std::unique_ptr<ProgressBar> progress_;
  std::uint64_t done_ = 0;
};

std::string image(const std::string& name, const std::string& alt) { return "![" + alt + "](" + name + ")\n\n"; }

// ---- sections ----

void workspaceSection(Report& r) {
  const KinematicsModel model(io::loadRobotYaml(r.config("robots/robot_2m.yaml")));
  WorkspaceSweepOptions sweep;
  sweep.samples = r.quick() ? 20000 : 200000;
  WorkspaceSweepOptions drawn = sweep;  // fewer points drawn: the same picture, a smaller PNG
  drawn.samples = std::min<std::uint64_t>(sweep.samples, 20000);
  writeWorkspaceFigure(model, drawn, r.png("workspace.png"));
  r.advance();
  plot::Range z, radial, reach;
  sweep.fixed_alpha = true;
  sweep.alpha = model.robot().limits.alpha_max;
  sweepWorkspace(model, sweep, [&](const std::vector<WorkspaceSample>& chunk) {
    for (const WorkspaceSample& s : chunk) {
      z.include(s.p_BaseTip_Base.z());
      radial.include(s.p_BaseTip_Base.head<2>().norm());
      reach.include(s.p_BaseTip_Base.norm());
    }
  });
  r.advance();
  const double length = model.robot().backbone.equilibrium_length_m;
  nlohmann::json j = {{"robot", "config/robots/robot_2m.yaml"}, {"length_m", length}, {"samples", sweep.samples},
                      {"surface_z_min_m", z.min}, {"surface_z_max_m", z.max}, {"surface_lateral_max_m", radial.max},
                      {"surface_distance_min_m", reach.min}, {"surface_distance_max_m", reach.max}};
  std::string md = "The 2 m robot (Eq. 32, uniform samples). At full length the tip stays on a thin shell (a "
                   "steering surface: distance from the base " + fixed(reach.min, 2) + " to " + fixed(reach.max, 2) +
                   " m, the sPAMs also shorten the backbone); growth fills the volume below it, as in Fig. 8.\n\n"
                   "| | paper (Fig. 8) | here |\n|---|---|---|\n"
                   "| steering surface at 2 m | roughly 2-D, z from about -1 to 2 m | z " + fixed(z.min, 2) + " to " + fixed(z.max, 2) +
                   " m, lateral up to " + fixed(radial.max, 2) + " m |\n"
                   "| with growth | solid volume, union of surfaces 0-2 m | union of surfaces alpha " +
                   fixed(model.robot().limits.alpha_min, 2) + "-1 (figure, lower row) |\n\n" +
                   image("workspace.png", "Fig. 8: workspace of the 2 m robot");
  r.section("workspace", "Workspace of the 2 m robot (Fig. 8)", j, md);
}

void jacobianSection(Report& r) {
  const KinematicsModel model(io::loadRobotYaml(r.config("robot.yaml")));
  const experiments::JacobianConsistency c = experiments::jacobianConsistency(model, r.quick() ? 2000 : 20000, 12);
  writeJacobianFigure(c, r.png("jacobian_consistency.png"));
  r.advance();
  nlohmann::json j = {{"robot", "config/robot.yaml"}, {"samples", c.samples.size()},
                      {"definition", "J0 = straight robot (p = 0) at the same alpha; per pressure column: ratio |J^(i)|/|J0^(i)| "
                                     "and angle(J^(i), J0^(i)); Eq. 48 and Eq. 49 per configuration; image J_s with the target "
                                     "centred, far (Eq. 39), beta = 0; physical J rows in the base frame"}};
  std::string md = "Per pressure column i, the column at a sampled configuration against the straight robot's at "
                   "the same length (J0 = J(alpha, p = 0)): the ratio of magnitudes and the angle between them, "
                   "over " + std::to_string(c.samples.size()) + " uniform samples of Eq. 32 on the 42 cm robot; "
                   "Eq. 48 and Eq. 49 per configuration. The image Jacobian is evaluated with the target centred "
                   "and far (Eq. 39); the physical Jacobian's rows are in the base frame.\n\n"
                   "| Jacobian | column ratio min..max | max angle [deg] | mean angle [deg] | max abs Eq. 48 | max Eq. 49 [deg] | paper |\n"
                   "|---|---|---|---|---|---|---|\n";
  const char* paper[] = {"within a factor 0.7 and 40 deg", "off by a factor 2 and 110 deg (physical J)", "(same)"};
  for (int k = 0; k < experiments::kJacobianKinds; ++k) {
    const experiments::ConsistencySummary& s = c.summary[k];
    const std::string name = experiments::jacobianKindName(static_cast<experiments::JacobianKind>(k));
    j[name] = {{"ratio_min", s.ratio_min}, {"ratio_max", s.ratio_max}, {"angle_max_deg", s.angle_max_deg},
               {"angle_mean_deg", s.angle_mean_deg}, {"eq48_max_abs", s.eq48_max_abs}, {"eq49_max_deg", s.eq49_max_deg}};
    md += "| " + name + " | " + fixed(s.ratio_min, 2) + ".." + fixed(s.ratio_max, 2) + " | " + fixed(s.angle_max_deg, 1) +
          " | " + fixed(s.angle_mean_deg, 1) + " | " + fixed(s.eq48_max_abs, 2) + " | " + fixed(s.eq49_max_deg, 1) + " | " +
          paper[k] + " |\n";
  }
  md += "\n" + image("jacobian_consistency.png", "Fig. 12: Jacobian consistency");
  r.section("jacobian", "Jacobian consistency over the workspace (Fig. 12, Eqs. 48-49)", j, md);
}

void curvatureSection(Report& r) {
  std::vector<experiments::GrowthTrial> trials;
  for (const char* file : {"fig15_growth_1p24kpa.yaml", "fig15_growth_3p83kpa.yaml", "fig15_growth_6p41kpa.yaml",
                           "fig15_growth_9p00kpa.yaml"}) {
    trials.push_back(experiments::runGrowthTrial(r.scenario(file)));
    r.advance();
  }
  const sim::Scenario s = r.scenario("fig15_growth_1p24kpa.yaml");
  std::vector<CurvatureSample> points;
  for (const auto& t : trials) points.push_back({t.pressure_kpa, t.fit.curvature_per_m});
  const CurvatureFit fit = fitCurvatureCoefficients(points);
  const int spam = trials.front().spam_index;
  const auto model_k = KinematicsModel(s.robot).curvatureCoefficients(spam);
  const auto truth_k = KinematicsModel(s.truth).curvatureCoefficients(spam);
  writeCurvatureFigure(trials, {{"model", model_k}, {"true robot", truth_k}, {"Eq. 52 fit", fit.coefficients}},
                       s.robot.limits.max_pressure_kpa, r.png("curvature.png"));
  writeGrowthFigure(trials, r.png("growth.png"));
  nlohmann::json jt = nlohmann::json::array();
  std::string table = "| pressure [kPa] | curvature [1/m] | model Eq. 52 [1/m] | constant-curvature RMS [mm] |\n|---|---|---|---|\n";
  double worst_rms = 0.0;
  for (const auto& t : trials) {
    const double predicted = model_k.curvatureAt(t.pressure_kpa);
    jt.push_back({{"pressure_kpa", t.pressure_kpa}, {"curvature_per_m", t.fit.curvature_per_m}, {"model_curvature_per_m", predicted},
                  {"rms_error_m", t.fit.rms_error_m}, {"points", t.points.size()}});
    table += "| " + fixed(t.pressure_kpa, 2) + " | " + fixed(t.fit.curvature_per_m, 3) + " | " + fixed(predicted, 3) + " | " +
             fixed(1000 * t.fit.rms_error_m, 2) + " |\n";
    worst_rms = std::max(worst_rms, t.fit.rms_error_m);
  }
  const nlohmann::json j = {{"trials", jt},
                            {"eq52_fit", {{"k1_per_m_kpa", fit.coefficients.k1_per_m_kpa}, {"k2_per_kpa", fit.coefficients.k2_per_kpa}, {"rms_per_m", fit.rms_error_per_m}}},
                            {"model", {{"k1_per_m_kpa", model_k.k1_per_m_kpa}, {"k2_per_kpa", model_k.k2_per_kpa}}},
                            {"truth", {{"k1_per_m_kpa", truth_k.k1_per_m_kpa}, {"k2_per_kpa", truth_k.k2_per_kpa}}},
                            {"max_constant_curvature_rms_m", worst_rms}};
  const std::string md = "Four open-loop growth trials at constant pressure in sPAM " + std::to_string(spam + 1) +
                         " (the paper's 0.18, 0.555, 0.93, 1.305 psi), on a table (gravity off, as in the paper). Each "
                         "trial's curvature is fitted to its tip positions (`vine calibrate growth`'s fit), and Eq. 52 "
                         "to the four curvatures (`vine calibrate curvature`'s fit).\n\n" + table +
                         "\n| | paper | here |\n|---|---|---|\n"
                         "| Fig. 14: Eq. 52 fit | k1, k2 fitted to 4 trials; curvature saturates with pressure | k1 = " +
                         fixed(fit.coefficients.k1_per_m_kpa, 4) + " 1/(m kPa), k2 = " + fixed(fit.coefficients.k2_per_kpa, 4) + " 1/kPa (model: " +
                         fixed(model_k.k1_per_m_kpa, 4) + ", " + fixed(model_k.k2_per_kpa, 4) + "; true robot: " + fixed(truth_k.k1_per_m_kpa, 4) + ", " +
                         fixed(truth_k.k2_per_kpa, 4) + "), RMS " + fixed(fit.rms_error_per_m, 4) + " 1/m |\n"
                         "| Fig. 15: growth at constant pressure | constant curvature (strong agreement) | worst RMS deviation "
                         "from a constant-curvature arc " + fixed(1000 * worst_rms, 2) + " mm |\n\n" +
                         image("curvature.png", "Fig. 14: curvature vs pressure") + image("growth.png", "Fig. 15: growth trials");
  r.section("curvature", "Curvature against pressure and constant-curvature growth (Figs. 14, 15)", j, md);
}

void bodeSection(Report& r) {
  std::vector<BodeCurve> curves;
  nlohmann::json j = nlohmann::json::object();
  std::string table = "| length | cutoff [Hz] | lag at 2 Hz [deg] |\n|---|---|---|\n";
  bool falling = true;
  for (int inches : {30, 46, 66, 91}) {
    const sim::Scenario s = r.scenario("fig16_bode_" + std::to_string(inches) + "in.yaml");
    const std::vector<experiments::BodePoint> bode = experiments::measureBode(s);
    const double cutoff = experiments::cutoffHz(bode);
    falling = falling && (curves.empty() || cutoff < curves.back().cutoff_hz);
    curves.push_back({std::to_string(inches) + " in", bode, cutoff});
    nlohmann::json points = nlohmann::json::array();
    for (const auto& p : bode) points.push_back({{"frequency_hz", p.frequency_hz}, {"magnitude", p.magnitude}, {"phase_lag_deg", p.phase_lag_deg}});
    j[std::to_string(inches) + "in"] = {{"cutoff_hz", cutoff}, {"points", points}};
    table += "| " + std::to_string(inches) + " in | " + fixed(cutoff, 3) + " | " + fixed(bode.back().phase_lag_deg, 0) + " |\n";
    r.advance();
  }
  j["cutoff_falls_with_length"] = falling;
  writeBodeFigure(curves, r.png("bode.png"));
  const std::string md = "Antagonistic sinusoidal sweeps (sPAMs 1 and 2, 5 +- 4 kPa, 0.05-2 Hz) on robots of the four "
                         "lengths; magnitude = half peak-to-peak curvature over the static one, cutoff where it drops "
                         "below 1/sqrt(2).\n\n" + table +
                         "\n| | paper (Fig. 16) | here |\n|---|---|---|\n| cutoff | below 0.5 Hz for all four, falling with length, "
                         "first order (lag toward 90 deg) | " + std::string(falling ? "falls" : "does not fall") +
                         " with length (table) |\n\n" + image("bode.png", "Fig. 16: Bode plot");
  r.section("bode", "Bode plot at four lengths (Fig. 16)", j, md);
}

nlohmann::json runJson(const experiments::ClosedLoopRun& run) {
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : run.summary.targets) {
    targets.push_back({{"name", t.name}, {"reached", t.reached}, {"closest_approach_m", t.closest_approach_m}});
  }
  return {{"calibration_ok", run.summary.calibration_ok}, {"calibration_s", run.summary.calibration_s},
          {"step_at_s", run.step.step_at_s}, {"initial_error_deg", run.step.initial_error_deg},
          {"settle_s", finiteOrNull(run.step.settle_s)}, {"overshoot_percent", run.step.overshoot_percent},
          {"final_error_deg", run.step.final_error_deg}, {"segment_end_s", run.step.end_s}, {"max_pressure_kpa", run.summary.max_pressure_kpa},
          {"mean_total_pressure_kpa", run.mean_total_pressure_kpa}, {"all_reached", run.summary.allReached()},
          {"targets", targets}, {"wall_s", run.summary.wall_s}};
}

// The scenario's goal: the step settles within 2 s (Fig. 17); the targets are reached (19, 20).
bool goalMet(const ClosedLoopScenario& c, const experiments::ClosedLoopRun& run) {
  return c.section == "step" ? run.step.settle_s <= 2.0 : run.summary.allReached();
}

// Fig. 19's point: the servo lowers the pressure as the robot lengthens. The leading sPAM's
// pressure at its peak and its lowest after it, within the step's segment.
std::string pressureStory(const experiments::ClosedLoopRun& run) {
  const experiments::ClosedLoopTrace& t = run.trace;
  if (t.t_s.empty()) return "";
  std::size_t peak = 0, end = 0;
  int spam = 0;
  for (std::size_t k = 0; k < t.t_s.size() && t.t_s[k] <= run.step.end_s; ++k) {
    end = k;
    if (t.pressure_kpa[k].maxCoeff() > t.pressure_kpa[peak].maxCoeff()) peak = k;
  }
  t.pressure_kpa[peak].maxCoeff(&spam);
  std::size_t low = peak;
  for (std::size_t k = peak; k <= end; ++k) low = t.pressure_kpa[k][spam] < t.pressure_kpa[low][spam] ? k : low;
  const auto at = [&](std::size_t k) {
    return fixed(t.pressure_kpa[k][spam], 2) + " kPa (t = " + fixed(t.t_s[k], 1) + " s, alpha " + fixed(t.alpha[k], 2) + ")";
  };
  return "the leading sPAM " + std::to_string(spam + 1) + " peaks at " + at(peak) + " and falls to " + at(low);
}

// What became of the targets the servo moved on to after the step's (the true error when it
// took each up and at its end): a target it never turned to shows here.
std::string laterTargets(const experiments::ClosedLoopRun& run, const sim::Scenario& s, nlohmann::json& json) {
  const experiments::ClosedLoopTrace& t = run.trace;
  std::string text;
  json["later_targets"] = nlohmann::json::array();
  for (std::size_t k = 1; k < t.t_s.size(); ++k) {
    if (t.designated[k] == t.designated[k - 1] || t.designated[k] < 0 || t.t_s[k] < run.step.step_at_s) continue;
    std::size_t end = k;
    while (end + 1 < t.t_s.size() && t.designated[end + 1] == t.designated[k]) ++end;
    const std::string& name = s.targets[t.designated[k]].name;
    json["later_targets"].push_back({{"name", name}, {"from_s", t.t_s[k]}, {"error_then_deg", t.error_deg[k]}, {"error_at_end_deg", t.error_deg[end]}});
    text += " At t = " + fixed(t.t_s[k], 2) + " s the servo moved on to " + name + ": true error " + fixed(t.error_deg[k], 1) +
            " deg then, " + fixed(t.error_deg[end], 1) + " deg at t = " + fixed(t.t_s[end], 1) + " s.";
  }
  return text;
}

void closedLoopSection(Report& r, const ClosedLoopScenario& c) {
  const experiments::ClosedLoopRun& run = r.closedLoop(c, kLaws.front());
  const sim::Scenario s = r.scenario(c.file);
  std::vector<Eigen::Vector3d> targets;
  for (const auto& t : s.targets) targets.push_back(t.position_m);
  const std::string figure = "closed_loop_" + c.section + ".png";
  writeClosedLoopFigure(run, targets, c.title, r.png(figure));
  nlohmann::json j = runJson(run);
  j["scenario"] = "config/scenarios/" + c.file;
  j["goal_met"] = goalMet(c, run);
  const std::string later = laterTargets(run, s, j);
  std::string paper, here;
  if (c.section == "step") {
    paper = "pixel error below 5% within 2 s (rise and settling under 2 s)";
    here = "true angular error below 5% of the " + fixed(run.step.initial_error_deg, 1) + " deg step after " +
           fixed(run.step.settle_s, 2) + " s; overshoot " + fixed(run.step.overshoot_percent, 1) + "%";
  } else {
    paper = c.section == "light" ? "reaches the light, pressure falling as it lengthens (no oversteer)"
                                 : "reaches the destination after the waypoint left of the obstacle";
    here = "";
    for (const auto& t : run.summary.targets) {
      here += t.name + (t.reached ? " reached" : " not reached") + " (closest " + fixed(100 * t.closest_approach_m, 1) + " cm); ";
    }
    here += pressureStory(run);
  }
  const std::string md = "Scenario `config/scenarios/" + c.file + "`, all nodes in lockstep, servo as in the paper "
                         "(start-up calibration of the image Jacobian, Eq. 44, fixed conservative gains). " +
                         (run.summary.calibration_ok ? "Start-up calibration took " : "**The start-up calibration failed** (the servo never "
                                                                                      "steered) after ") +
                         fixed(run.summary.calibration_s, 1) + " s (simulated); times below are from its end." + later + "\n\n| | paper | here |\n|---|---|---|\n| result | " + paper + " | " + here +
                         " |\n| max sPAM set-point | | " + fixed(run.summary.max_pressure_kpa, 2) + " kPa |\n\n" + image(figure, c.title);
  r.section(c.section, c.title, j, md);
}

void calibrationSection(Report& r) {
  const sim::Scenario s = r.scenario("fig17_step_15deg.yaml");
  experiments::ModelAccuracyOptions o;
  if (r.quick()) {
    o.settle_s = 1.0;
    o.validation_triples = 10;
  }
  const experiments::ModelAccuracy m = experiments::measureModelAccuracy(s, o);
  r.advance();
  writeCalibrationFigure(m, r.png("calibration.png"));
  const auto stats = [](const experiments::ErrorStats& e) { return nlohmann::json{{"mean_m", e.mean_m}, {"max_m", e.max_m}}; };
  const nlohmann::json j = {{"samples", m.samples.size()}, {"validation_samples", m.validation.size()}, {"noise_m", o.noise_m},
                            {"robot_length_m", m.robot_length_m}, {"before", stats(m.before_fit)}, {"after", stats(m.after_fit)},
                            {"validation_before", stats(m.before_validation)}, {"validation_after", stats(m.after_validation)},
                            {"noise_estimate_m", m.after.noise_estimate_m}, {"iterations", m.after.iterations}};
  const auto cm = [](double v) { return fixed(100 * v, 2); };
  const std::string md = "The true robot (horizontal, gravity, tip mass) is held at " + std::to_string(o.random_triples) +
                         " random pressure triples plus the three primary-direction trials; a simulated electromagnetic "
                         "tracker (its own frame, " + fixed(1000 * o.noise_m, 1) + " mm noise per axis) measures the tip. "
                         "`vine calibrate`'s fit (vine::calibrate: registration and robot) then fits the controller's "
                         "model. Before = the nominal model with only the registration fitted. Validation: " +
                         std::to_string(m.validation.size()) + " fresh triples, not fitted.\n\n"
                         "| tip error | paper (Sec. V-A) | before calibration | after calibration |\n|---|---|---|---|\n"
                         "| mean, fitted samples | 5.5 cm on 42 cm | " + cm(m.before_fit.mean_m) + " cm | " + cm(m.after_fit.mean_m) + " cm |\n"
                         "| max, fitted samples | | " + cm(m.before_fit.max_m) + " cm | " + cm(m.after_fit.max_m) + " cm |\n"
                         "| mean, validation | | " + cm(m.before_validation.mean_m) + " cm | " + cm(m.after_validation.mean_m) + " cm |\n"
                         "| max, validation | | " + cm(m.before_validation.max_m) + " cm | " + cm(m.after_validation.max_m) + " cm |\n\n" +
                         image("calibration.png", "Sec. V-A: tip errors");
  r.section("calibration", "Model accuracy after calibration (Sec. V-A)", j, md);
}

// Closed loop with growth: Fig. 19 in lockstep, the servo using each estimator's
// beta (its own start-up calibration each), the servo's beta against the true one per frame.
std::string closedLoopSpin(Report& r, nlohmann::json& j) {
  if (r.quick()) {  // three full lockstep runs: the full report only
    for (int k = 0; k < 3; ++k) r.advance();
    return "\n\nClosed-loop runs with growth: in the full report (not --quick).\n";
  }
  const sim::Scenario s = r.scenario("fig19_grow_to_light.yaml", false);
  nodes::LockstepOptions options;
  options.servo = io::loadServoYaml(r.servoBasePath(), s.robot);
  std::string md = "\n\nClosed loop with growth: Fig. 19 (" + fixed(s.growth.initial_alpha, 2) + " to " +
                   "full growth, saturation, hysteresis, spin drifting), each estimator driving the servo; the "
                   "servo's beta against the true one every frame of the scenario phase:\n\n"
                   "| estimator | RMS error [deg] | max error [deg] | light reached |\n|---|---|---|---|\n";
  const std::pair<const char*, servo::SpinEstimatorKind> kinds[] = {
      {"eq50", servo::SpinEstimatorKind::kEq50},
      {"model_aided", servo::SpinEstimatorKind::kModelAided},
      {"bend_checked", servo::SpinEstimatorKind::kBendChecked}};
  for (const auto& [name, kind] : kinds) {
    const experiments::ClosedLoopSpinRun run = experiments::runClosedLoopSpin(s, options, kind);
    r.advance();
    j["closed_loop_fig19"][name] = {{"rms_deg", run.beta.rms_deg}, {"max_deg", run.beta.max_deg},
                                    {"samples", run.samples}, {"reached", run.summary.allReached()}};
    md += std::string("| ") + name + " | " + fixed(run.beta.rms_deg, 2) + " | " + fixed(run.beta.max_deg, 2) +
          " | " + (run.summary.allReached() ? "yes" : "no") + " |\n";
  }
  return md + "\nbend_checked (the default spin.estimator) scales the model's bend so that the optical axis's elevation "
              "from gravity, which a spin does not change, matches the IMU's (docs/servo.md; the tube's sag as a second "
              "explanation is opt-in, spin.bend_check_droop).\n";
}

void spinSection(Report& r) {
  const sim::Scenario s = r.scenario("fig17_step_15deg.yaml");
  experiments::SpinRunOptions o;
  if (r.quick()) o.duration_s = 12.0;
  const experiments::SpinRun run = experiments::runSpinExperiment(s, o);
  r.advance();
  writeSpinFigure(run, r.png("spin.png"));
  nlohmann::json j = {{"samples", run.samples}, {"duration_s", o.duration_s}, {"max_bend_deg", run.max_bend_deg},
                            {"eq50", {{"rms_deg", run.eq50.rms_deg}, {"max_deg", run.eq50.max_deg}}},
                            {"model_aided", {{"rms_deg", run.model_aided.rms_deg}, {"max_deg", run.model_aided.max_deg}}}};
  const std::string md = "Horizontal base; the robot bends up to " + fixed(run.max_bend_deg, 0) + " deg in a turning "
                         "direction while the camera spins +-" + fixed(o.spin_amplitude_deg, 0) + " deg; each IMU sample "
                         "(100 Hz, noise and bias) gives Eq. 50 and the model-aided estimate (the controller's model at "
                         "the measured pressures). Error against the true beta over " + std::to_string(run.samples) +
                         " observable samples:\n\n| estimate | RMS error [deg] | max error [deg] |\n|---|---|---|\n"
                         "| Eq. 50 (paper) | " + fixed(run.eq50.rms_deg, 2) + " | " + fixed(run.eq50.max_deg, 2) + " |\n"
                         "| model-aided | " + fixed(run.model_aided.rms_deg, 2) + " | " + fixed(run.model_aided.max_deg, 2) + " |\n\n"
                         "The paper's Eq. 50 is exact only for a straight robot.\n\n" + image("spin.png", "spin estimates") +
                         closedLoopSpin(r, j);
  r.section("spin", "Camera spin: Eq. 50 against the model-aided estimate", j, md);
}

void lawsSection(Report& r) {
  nlohmann::json j = nlohmann::json::object();
  std::string md = "The same scenarios with three laws (each with its own start-up calibration). Settle: the true "
                   "angular error stays below 5% of the step (the last target the servo engages: Fig. 17's light B) until the run ends "
                   "or the tip passes the target; overshoot: the image error past the target along the step; pressure: the largest sPAM set-point and the mean total of "
                   "the three chambers; goal: Fig. 17 settled within 2 s, Figs. 19/20 every target reached.\n\n"
                   "| scenario | law | settle [s] | overshoot [%] | max set-point [kPa] | mean total pressure [kPa] | goal |\n"
                   "|---|---|---|---|---|---|---|\n";
  for (const ClosedLoopScenario& c : kClosedLoop) {
    for (const Law& law : kLaws) {
      const experiments::ClosedLoopRun& run = r.closedLoop(c, law);
      nlohmann::json row = runJson(run);
      row["goal_met"] = goalMet(c, run);
      j[c.section][law.key] = row;
      md += "| " + c.title + " | " + law.label + " | " + fixed(run.step.settle_s, 2) + " | " + fixed(run.step.overshoot_percent, 1) +
            " | " + fixed(run.summary.max_pressure_kpa, 2) + " | " + fixed(run.mean_total_pressure_kpa, 2) + " | " +
            (goalMet(c, run) ? "yes" : run.summary.calibration_ok ? "no" : "no (calibration failed)") + " |\n";
    }
  }
  r.section("laws", "The paper's law against Eq. 42 and length-aware gains", j, md);
}

// ---- contact (Figs. 18 and 20 and Sec. VI with the body against the scene) ----

struct ContactRun {
  std::string file, title, paper;
};
const std::vector<ContactRun> kContactRuns = {
    {"fig18_tunnel_contact.yaml", "Fig. 18: into a tunnel, through it, on to a light",
     "steered into the tunnel by its entrance, the light designated inside, reached after leaving the tunnel"},
    {"fig20_obstacle_contact.yaml", "Fig. 20: past an obstacle by a waypoint",
     "the waypoint left of the obstacle, then the destination, the body bearing on the obstacle"},
    {"growing_onto_table_to_light.yaml", "Sec. VI: resting on a table while steered",
     "the whole body moves when it bends (Sec. VI)"}};

// From the simulator's VINE_SIM_BODY messages of a run: how often the body touched the scene
// and how deep its deepest sample went.
struct ContactMeasures {
  int body_messages = 0, touching_messages = 0;
  double max_penetration_m = 0.0, max_normal_force_n = 0.0;
};

ContactMeasures contactMeasures(const std::vector<nodes::RecordedMessage>& recorded) {
  ContactMeasures m;
  bus::ChannelCounters counters;
  for (const nodes::RecordedMessage& message : recorded) {
    if (message.channel != bus::channels::kSimBody) continue;
    const auto body = bus::decodeChecked<vine_lcm::sim_body_t>(message.bytes.data(), message.bytes.size(), counters);
    if (!body) continue;
    ++m.body_messages;
    m.touching_messages += body->contact_count > 0;
    m.max_penetration_m = std::max(m.max_penetration_m, body->max_penetration_m);
    for (int k = 0; k < body->contact_count; ++k) {
      const double* f = body->contact_normal_force_n[k];
      m.max_normal_force_n = std::max(m.max_normal_force_n, std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
    }
  }
  return m;
}

void contactSection(Report& r) {
  nlohmann::json j = nlohmann::json::object();
  std::string md = "All nodes in lockstep with contact on (`sim/contact.hpp`: the tube's spheres against the scene, "
                   "a penalty in the quasi-static shape solve, Coulomb friction, eversion holding the body). Each "
                   "figure is `vine plot`'s tip path: the body every second (grey), at the end (orange), the contacts "
                   "at the end (crosses).\n\n| run | paper | here | touching | deepest |\n|---|---|---|---|---|\n";
  std::string figures;
  for (const ContactRun& c : kContactRuns) {
    const sim::Scenario s = r.scenario(c.file, false);
    const experiments::ClosedLoopRun& run = r.recordedRun(c.file);
    const ContactMeasures m = contactMeasures(run.recorded);
    const std::string name = c.file.substr(0, c.file.find('.'));
    const std::string figure = "contact_" + name + ".png";
    RunPlots plots(s.camera);
    std::vector<Eigen::Vector3d> targets_Base;
    for (const sim::TargetSpec& t : s.targets) targets_Base.push_back(t.position_m);
    plots.setTargets(std::move(targets_Base));
    for (const nodes::RecordedMessage& m : run.recorded) plots.add(m.utime, m.channel, m.bytes.data(), m.bytes.size());
    plots.writeTipPath(r.png(figure), c.title);
    nlohmann::json row = runJson(run);
    const double touching = m.body_messages > 0 ? static_cast<double>(m.touching_messages) / m.body_messages : 0.0;
    row["touching_fraction"] = touching;
    row["max_penetration_m"] = m.max_penetration_m;
    row["max_normal_force_n"] = m.max_normal_force_n;
    j[name] = row;
    std::string here;
    for (const auto& t : run.summary.targets) {
      here += t.name + (t.reached ? " reached" : " **not reached**") + " (closest " + fixed(100 * t.closest_approach_m, 1) + " cm); ";
    }
    md += "| `" + name + "` | " + c.paper + " | " + here + " | " + fixed(100 * touching, 0) + " % of the run | " +
          fixed(1e3 * m.max_penetration_m, 2) + " mm |\n";
    figures += "`config/scenarios/" + c.file + "`\n\n" + image(figure, c.title);
  }
  r.section("contact", "Contact: the paper's tunnel, obstacle and resting runs (Figs. 18, 20; Sec. VI)", j, md + "\n" + figures);
}

// Work units per section for the progress bar.
std::uint64_t unitsOf(const std::string& section) {
  if (section == "curvature" || section == "bode") return 4;
  if (section == "workspace") return 2;
  if (section == "laws") return 9;
  if (section == "spin") return 4;  // the open-loop bend and three closed-loop runs
  if (section == "contact") return 3;
  return 1;
}

void prepareOutDir(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir) || access(dir.c_str(), W_OK) != 0) {
    throw InvalidInput("--out: cannot write to folder '" + dir + "'" + (error ? " (" + error.message() + ")" : ""));
  }
}

}  // namespace

const std::vector<std::string>& reportSections() {
  static const std::vector<std::string> sections = {"workspace", "jacobian", "curvature", "bode", "step",
                                                    "light",     "obstacle", "contact",     "calibration", "spin",
                                                    "laws"};
  return sections;
}

std::set<std::string> parseReportSections(const std::string& only) {
  if (only.empty()) return {kSections.begin(), kSections.end()};
  std::vector<std::string_view> fields;
  io::splitCsvLine(only, fields);
  std::set<std::string> chosen;
  for (std::string_view f : fields) {
    if (std::find(kSections.begin(), kSections.end(), f) == kSections.end()) {
      std::string all;
      for (const std::string& s : kSections) all += (all.empty() ? "" : ", ") + s;
      throw InvalidInput("--only: unknown section '" + std::string(f) + "' (sections: " + all + ")");
    }
    chosen.insert(std::string(f));
  }
  return chosen;
}

ReportFiles writeReport(const ReportOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const std::set<std::string> sections = parseReportSections(o.only);
  // Every input is read and checked before anything runs or is written.
  const sim::Scenario check = sim::loadScenarioYaml(o.config_dir + "/scenarios/fig17_step_15deg.yaml");
  io::loadServoYaml(o.servo_config_path, check.robot);
  io::loadRobotYaml(o.config_dir + "/robots/robot_2m.yaml");
  prepareOutDir(o.out_dir);
  plot::DrawingBatch batch;  // every figure of the report in one Python process
  Report r(o, sections);
  std::uint64_t units = 0;
  for (const std::string& s : sections) units += unitsOf(s);
  r.startProgress(units);
  const std::map<std::string, std::function<void()>> run = {
      {"workspace", [&] { workspaceSection(r); }},         {"jacobian", [&] { jacobianSection(r); }},
      {"curvature", [&] { curvatureSection(r); }},         {"bode", [&] { bodeSection(r); }},
      {"step", [&] { closedLoopSection(r, kClosedLoop[0]); }}, {"light", [&] { closedLoopSection(r, kClosedLoop[1]); }},
      {"obstacle", [&] { closedLoopSection(r, kClosedLoop[2]); }}, {"contact", [&] { contactSection(r); }},
      {"calibration", [&] { calibrationSection(r); }},
      {"spin", [&] { spinSection(r); }},                   {"laws", [&] { lawsSection(r); }}};
  for (const std::string& s : kSections) {  // the page's order
    if (r.selected(s)) run.at(s)();
  }
  batch.draw();
  r.finish(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return {o.out_dir + "/report.md", o.out_dir + "/report.json"};
}

}  // namespace vine::tools
