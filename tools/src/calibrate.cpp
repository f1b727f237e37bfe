#include "vine/tools/calibrate.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"
#include "vine/io/numbers.hpp"
#include "vine/io/robot_yaml.hpp"
#include "vine/plot/figure.hpp"
#include "vine/tools/calibrate_figures.hpp"
#include "vine/tools/json_support.hpp"
#include "vine/tools/report_figures.hpp"

namespace vine::tools {
namespace {

const std::vector<std::string> kSampleColumns = {"alpha", "p1_kpa", "p2_kpa", "p3_kpa",
                                                 "x_m",   "y_m",    "z_m"};
const std::vector<std::string> kCurvatureColumns = {"pressure_kpa", "curvature_per_m"};
const std::vector<std::string> kGrowthColumns = {"pressure_kpa", "length_m", "x_m", "y_m"};

// ---- shared helpers ----

std::string atLine(const std::string& path, const io::NumericTable& table, std::size_t row) {
  return path + ":" + std::to_string(table.line_numbers[row]) + ": ";
}

// Runs `check` on every row's value; a failure names file:line and the column (the key).
template <typename Value, typename Check>
void checkRows(const std::string& path, const io::NumericTable& table,
               const std::vector<Value>& values, Check check) {
  for (std::size_t r = 0; r < values.size(); ++r) {
    try {
      check(values[r]);
    } catch (const InvalidInput& e) {
      throw InvalidInput(atLine(path, table, r) + e.what());
    }
  }
}

// Library messages about the data as a whole ("12 samples for 16 parameters") name the file.
template <typename Fn>
auto namingFile(const std::string& path, Fn fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const InvalidInput& e) {
    throw InvalidInput(path + ": " + e.what());
  }
}

void requirePng(const std::string& path, const std::string& option) {
  if (!path.empty() && std::filesystem::path(path).extension() != ".png") {
    throw InvalidInput(option + ": '" + path + "' must end in .png");
  }
}

void requireWritableFolderOf(const std::string& path, const std::string& option) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw InvalidInput(option + ": folder '" + parent.string() + "' does not exist");
  }
}

void createFolder(const std::string& dir, const std::string& option) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    throw InvalidInput(option + ": cannot create folder '" + dir + "'");
  }
}

nlohmann::json estimateJson(double value, const std::optional<double>& std_dev) {
  return {{"value", value}, {"std", std_dev ? nlohmann::json(*std_dev) : nlohmann::json()}};
}

nlohmann::json optionalVectorJson(const std::array<std::optional<double>, 3>& values) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& v : values) out.push_back(v ? nlohmann::json(*v) : nlohmann::json());
  return out;
}

// ---- vine calibrate ----

RobustLoss lossNamed(const std::string& name) {
  if (name == "huber") return RobustLoss::kHuber;
  if (name == "cauchy") return RobustLoss::kCauchy;
  if (name == "none") return RobustLoss::kNone;
  throw InvalidInput("--loss: '" + name + "' is not one of huber, cauchy, none");
}

CalibrationOptions libraryOptions(const CalibrateOptions& o) {
  CalibrationOptions c;
  c.register_tracker = !o.base_frame;
  c.fit_angles = !o.fix_angles;
  c.fit_robot = !o.registration_only;
  c.loss = lossNamed(o.loss);
  c.loss_scale_m = o.loss_scale_m;
  c.noise_m = o.noise_m;
  c.holdout_fraction = o.holdout;
  c.holdout_seed = o.seed;
  c.max_iterations = o.max_iterations;
  try {
    c.validate();
  } catch (const InvalidInput& e) {  // name the command-line option, not the field
    static const std::vector<std::pair<std::string, std::string>> kFlags = {
        {"loss_scale_m", "--loss-scale-m"}, {"noise_m", "--noise-m"},
        {"holdout_fraction", "--holdout"}, {"max_iterations", "--max-iterations"}};
    std::string message = e.what();
    for (const auto& [field, flag] : kFlags) {
      if (message.rfind(field + ":", 0) == 0) message.replace(0, field.size(), flag);
    }
    throw InvalidInput(message);
  }
  return c;
}

nlohmann::json calibrationJson(const CalibrationResult& r, std::size_t n_samples,
                               const CalibrateOptions& o) {
  nlohmann::json parameters = nlohmann::json::object(), fixed = nlohmann::json::object();
  for (const ParameterEstimate& e : r.parameters) parameters[e.name] = estimateJson(e.value, e.std_dev);
  for (const FixedParameter& f : r.fixed) fixed[f.name] = {{"value", f.value}, {"reason", f.reason}};
  nlohmann::json j = {
      {"n_samples", n_samples},
      {"n_fit_samples", r.fit_indices.size()},
      {"mean_error_m", r.mean_error_m},
      {"median_error_m", r.median_error_m},
      {"max_error_m", r.max_error_m},
      {"residual_std_m", r.residual_std_m},
      {"noise_estimate_m", r.noise_estimate_m},
      {"free_parameters", r.free_parameters},
      {"parameters", parameters},
      {"base_in_tracker",
       {{"rotation", matrixRowsJson(r.base_in_tracker.R_TrackerBase)},
        {"translation_m", vectorJson(r.base_in_tracker.p_TrackerBase_Tracker)},
        {"rotation_std_rad", optionalVectorJson(r.rotation_std_rad)},
        {"translation_std_m", optionalVectorJson(r.translation_std_m)}}},
      {"fixed", fixed},
      {"warnings", r.warnings},
      {"angles_from_primary_trials", r.initialisation.angle_from_trials},
      {"loss", {{"type", o.loss}, {"scale_m", o.loss_scale_m}}},
      {"noise_m", o.noise_m ? nlohmann::json(*o.noise_m) : nlohmann::json()},
      {"solver", {{"iterations", r.iterations}, {"report", r.termination}}},
      {"errors_m", r.errors_m}};  // per sample, in file order
  if (r.holdout_mean_error_m) {
    j["holdout_mean_error_m"] = *r.holdout_mean_error_m;
    j["n_holdout_samples"] = r.holdout_indices.size();
    nlohmann::json lines = nlohmann::json::array();
    for (std::size_t k : r.holdout_indices) lines.push_back(k + 2);  // the header is line 1
    j["holdout_lines"] = lines;
  }
  return j;
}

void writeCalibrationReport(const std::string& dir, const CalibrationResult& r,
                            const std::vector<TipSample>& samples, const nlohmann::json& json) {
  createFolder(dir, "--report");
  const std::filesystem::path folder(dir);
  plot::DrawingBatch batch;  // both figures in one Python process
  writeTipFigure(r, samples, (folder / "tips.png").string());
  writeErrorHistogram(r, (folder / "errors.png").string());
  batch.draw();
  io::writeTextFileAtomically((folder / "calibration.json").string(), json.dump(2) + "\n");
}

// ---- vine calibrate curvature ----

// Fig. 14: the measurements, the Eq. 52 fit and the robot file's curve (if given).
void writeCurvaturePlot(const std::vector<CurvatureSample>& samples, const CurvatureFit& fit,
                        const std::optional<KinematicsModel::CurvatureCoefficients>& model, int spam,
                        const std::string& path) {
  char fit_label[96];
  std::snprintf(fit_label, sizeof fit_label, "Eq. 52 fit: k1 = %.3g 1/(m kPa), k2 = %.3g 1/kPa",
                fit.coefficients.k1_per_m_kpa, fit.coefficients.k2_per_kpa);
  std::vector<CurvatureCurve> curves = {{fit_label, fit.coefficients}};
  if (model) curves.push_back({"the robot file's model (sPAM " + std::to_string(spam) + ")", *model});
  double p_max_kpa = 0.0;
  for (const CurvatureSample& s : samples) p_max_kpa = std::max(p_max_kpa, 1.1 * s.pressure_kpa);
  writeCurvatureFigure(samples, "measured", curves, p_max_kpa, path);
}

// ---- vine calibrate synthesize ----

void appendRow(std::string& out, std::initializer_list<double> values) {
  bool first = true;
  for (double v : values) {
    if (!first) out.push_back(',');
    first = false;
    io::appendNumber(out, v);
  }
  out.push_back('\n');
}

std::string samplesCsv(const std::vector<TipSample>& samples) {
  std::string out = "alpha,p1_kpa,p2_kpa,p3_kpa,x_m,y_m,z_m\n";
  for (const TipSample& s : samples) {
    appendRow(out, {s.alpha, s.pressures_kpa[0], s.pressures_kpa[1], s.pressures_kpa[2],
                    s.x_tracker_m[0], s.x_tracker_m[1], s.x_tracker_m[2]});
  }
  return out;
}

// Growth trials: trial k uses seed + 1000 + k, so they do not depend on the sample count.
std::string growthCsv(const RobotParameters& truth, const SynthesizeCalibrationOptions& o) {
  std::string out = "pressure_kpa,length_m,x_m,y_m\n";
  for (std::size_t k = 0; k < o.growth_pressures_kpa.size(); ++k) {
    for (const GrowthTrialPoint& p : synthesizeGrowthTrial(truth, o.growth_spam - 1, o.growth_pressures_kpa[k],
                                                           o.growth_step_m, o.growth_noise_m,
                                                           o.data.seed + 1000 + k)) {
      appendRow(out, {o.growth_pressures_kpa[k], p.length_m, p.p_m.x(), p.p_m.y()});
    }
  }
  return out;
}

nlohmann::json truthJson(const RobotParameters& truth, const SynthesizeCalibrationOptions& o,
                         const SyntheticData& data) {
  nlohmann::json outlier_lines = nlohmann::json::array();
  for (std::size_t j : data.outlier_indices) outlier_lines.push_back(j + 2);  // header is line 1
  const auto eq52 = KinematicsModel(truth).curvatureCoefficients(o.growth_spam - 1);
  const RigidTransform& t = o.base_in_tracker;
  return {{"robot", o.robot_path},
          {"seed", o.data.seed},
          {"samples", {{"random_triples", o.data.random_samples},
                       {"primary_pressure_kpa", o.data.primary_pressure_kpa},
                       {"alpha", o.data.alpha},
                       {"noise_m", o.data.noise_m},
                       {"outlier_lines", outlier_lines},
                       {"outlier_displacement_m", {o.data.outlier_min_m, o.data.outlier_max_m}}}},
          {"base_in_tracker", {{"rotation", matrixRowsJson(t.R_TrackerBase)},
                               {"translation_m", vectorJson(t.p_TrackerBase_Tracker)}}},
          {"growth_trials", {{"spam", o.growth_spam},
                             {"pressures_kpa", o.growth_pressures_kpa},
                             {"step_m", o.growth_step_m},
                             {"noise_m", o.growth_noise_m},
                             {"eq52_k1_per_m_kpa", eq52.k1_per_m_kpa},
                             {"eq52_k2_per_kpa", eq52.k2_per_kpa}}}};
}

}  // namespace

std::vector<TipSample> readTipSamples(const std::string& path) {
  const io::NumericTable table = io::readNumericCsv(path, kSampleColumns);
  std::vector<TipSample> samples;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    samples.push_back({table.at(r, 0), Pressures(table.at(r, 1), table.at(r, 2), table.at(r, 3)),
                       Eigen::Vector3d(table.at(r, 4), table.at(r, 5), table.at(r, 6))});
  }
  checkRows(path, table, samples, checkTipSample);
  return samples;
}

nlohmann::json runCalibrate(const CalibrateOptions& o) {
  if (o.robot_path.empty() || o.data_path.empty() || o.output_path.empty()) {
    throw InvalidInput("calibrate: --robot, --data and --output are required");
  }
  const CalibrationOptions options = libraryOptions(o);
  requireWritableFolderOf(o.output_path, "--output");
  if (!o.report_dir.empty() && std::filesystem::exists(o.report_dir) &&
      !std::filesystem::is_directory(o.report_dir)) {
    throw InvalidInput("--report: '" + o.report_dir + "' exists and is not a folder");
  }
  const RobotParameters initial = io::loadRobotYaml(o.robot_path);
  const std::vector<TipSample> samples = readTipSamples(o.data_path);
  const CalibrationResult result =
      namingFile(o.data_path, [&] { return calibrate(initial, samples, options); });
  const nlohmann::json json = calibrationJson(result, samples.size(), o);
  if (!o.report_dir.empty()) writeCalibrationReport(o.report_dir, result, samples, json);
  io::writeRobotYaml(result.robot, o.output_path);
  return json;
}

std::vector<CurvatureSample> readCurvatureSamples(const std::string& path) {
  const io::NumericTable table = io::readNumericCsv(path, kCurvatureColumns);
  std::vector<CurvatureSample> samples;
  for (std::size_t r = 0; r < table.rows(); ++r) samples.push_back({table.at(r, 0), table.at(r, 1)});
  checkRows(path, table, samples, checkCurvatureSample);
  return samples;
}

nlohmann::json runCurvature(const CurvatureOptions& o) {
  requirePng(o.plot_path, "--plot");
  if (o.spam < 1 || o.spam > 3) throw InvalidInput("--spam: must be 1, 2 or 3");
  std::optional<KinematicsModel::CurvatureCoefficients> model;
  if (!o.robot_path.empty()) {
    model = KinematicsModel(io::loadRobotYaml(o.robot_path)).curvatureCoefficients(o.spam - 1);
  }
  const std::vector<CurvatureSample> samples = readCurvatureSamples(o.data_path);
  const CurvatureFit fit = namingFile(o.data_path, [&] { return fitCurvatureCoefficients(samples); });
  if (!o.plot_path.empty()) writeCurvaturePlot(samples, fit, model, o.spam, o.plot_path);
  nlohmann::json table = nlohmann::json::array();
  for (std::size_t j = 0; j < samples.size(); ++j) {
    table.push_back({{"pressure_kpa", samples[j].pressure_kpa},
                     {"curvature_per_m", samples[j].curvature_per_m},
                     {"fitted_per_m", samples[j].curvature_per_m + fit.residuals_per_m[j]}});
  }
  nlohmann::json j = {{"n_samples", samples.size()},
                      {"k1_per_m_kpa", estimateJson(fit.coefficients.k1_per_m_kpa, fit.k1_std_per_m_kpa)},
                      {"k2_per_kpa", estimateJson(fit.coefficients.k2_per_kpa, fit.k2_std_per_kpa)},
                      {"rms_error_per_m", fit.rms_error_per_m},
                      {"samples", table},
                      {"warnings", fit.warnings}};
  if (model) {
    j["model"] = {{"spam", o.spam}, {"k1_per_m_kpa", model->k1_per_m_kpa},
                  {"k2_per_kpa", model->k2_per_kpa}};
  }
  return j;
}

std::vector<experiments::GrowthTrial> readGrowthTrials(const std::string& path) {
  const io::NumericTable table = io::readNumericCsv(path, kGrowthColumns);
  std::vector<GrowthTrialPoint> points;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    points.push_back({table.at(r, 1), Eigen::Vector2d(table.at(r, 2), table.at(r, 3))});
    if (table.at(r, 0) < 0.0) throw InvalidInput(atLine(path, table, r) + "pressure_kpa: must be >= 0");
  }
  checkRows(path, table, points, checkGrowthTrialPoint);
  std::vector<experiments::GrowthTrial> trials;  // one per distinct pressure, in order of appearance
  for (std::size_t r = 0; r < table.rows(); ++r) {
    auto trial = std::find_if(trials.begin(), trials.end(), [&](const experiments::GrowthTrial& t) {
      return t.pressure_kpa == table.at(r, 0);
    });
    if (trial == trials.end()) {
      trial = trials.insert(trials.end(), experiments::GrowthTrial{});
      trial->pressure_kpa = table.at(r, 0);
    }
    trial->points.push_back(points[r]);
  }
  if (trials.empty()) throw InvalidInput(path + ": no tip positions");
  return trials;
}

nlohmann::json runGrowth(const GrowthOptions& o) {
  requirePng(o.plot_path, "--plot");
  if (!o.output_path.empty()) requireWritableFolderOf(o.output_path, "--output");
  std::vector<experiments::GrowthTrial> trials = readGrowthTrials(o.data_path);
  nlohmann::json list = nlohmann::json::array();
  std::string csv = "pressure_kpa,curvature_per_m\n";
  for (experiments::GrowthTrial& t : trials) {
    t.fit = namingFile(o.data_path + ": trial at " + formatNumber(t.pressure_kpa) + " kPa",
                       [&] { return fitGrowthTrialCurvature(t.points); });
    list.push_back({{"pressure_kpa", t.pressure_kpa},
                    {"n_points", t.points.size()},
                    {"curvature_per_m", estimateJson(t.fit.curvature_per_m, t.fit.curvature_std_per_m)},
                    {"rms_error_m", t.fit.rms_error_m}});
    io::appendNumber(csv, t.pressure_kpa);
    csv.push_back(',');
    io::appendNumber(csv, t.fit.curvature_per_m);
    csv.push_back('\n');
  }
  if (!o.plot_path.empty()) writeGrowthFigure(trials, o.plot_path, "measured");
  if (!o.output_path.empty()) io::writeTextFileAtomically(o.output_path, csv);
  return {{"trials", list}};
}

Eigen::Matrix3d rotationFromVectorDeg(const Eigen::Vector3d& rotation_vector_deg) {
  const Eigen::Vector3d w_rad = rotation_vector_deg * kPi / 180.0;
  if (!(w_rad.norm() > 0.0)) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(w_rad.norm(), w_rad.normalized()).toRotationMatrix();
}

void runSynthesizeCalibration(const SynthesizeCalibrationOptions& o) {
  if (o.growth_spam < 1 || o.growth_spam > 3) throw InvalidInput("--growth-spam: must be 1, 2 or 3");
  const RobotParameters truth = io::loadRobotYaml(o.robot_path);
  const SyntheticData data = synthesizeTipSamples(truth, o.base_in_tracker, o.data);
  const std::string growth = growthCsv(truth, o);
  createFolder(o.output_dir, "--output-dir");
  const std::filesystem::path dir(o.output_dir);
  io::writeTextFileAtomically((dir / "samples.csv").string(), samplesCsv(data.samples));
  io::writeTextFileAtomically((dir / "growth_trials.csv").string(), growth);
  io::writeTextFileAtomically((dir / "truth.json").string(), truthJson(truth, o, data).dump(2) + "\n");
}

}  // namespace vine::tools
