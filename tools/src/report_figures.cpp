#include "vine/tools/report_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vine/plot/figure.hpp"

namespace vine::tools {
namespace {

constexpr std::size_t kMaxScatterPoints = 8000;

// Side view (base x against base z) of the samples coloured by value on a colour bar.
void colouredSideView(plot::Figure& figure, int row, int col, const std::string& title, const std::string& bar_label,
                      const experiments::JacobianConsistency& c, double scale,
                      double (*value)(const experiments::ConsistencySample&, int), int kind) {
  std::vector<double> x, z, v;
  const std::size_t stride = 1 + c.samples.size() / kMaxScatterPoints;  // a readable, small figure
  for (std::size_t k = 0; k < c.samples.size(); k += stride) {
    const experiments::ConsistencySample& s = c.samples[k];
    x.push_back(s.p_BaseTip_Base.x());
    z.push_back(s.p_BaseTip_Base.z());
    v.push_back(value(s, kind));
  }
  figure.panel(row, col, title, "base x [m]", "base z [m]", {}, {}, true).colouredPoints(x, z, v, bar_label, 0.0, scale, 3.0);
}

double directionError(const experiments::ConsistencySample& s, int kind) { return s.kinds[kind].eq49_deg; }
// mean_i |J^(i)| / mean_i |J0^(i)| = 1 / (1 - Eq. 48).
double magnitudeRatio(const experiments::ConsistencySample& s, int kind) { return 1.0 / (1.0 - s.kinds[kind].eq48); }

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(a + (b - a) * i / (n - 1));
  return v;
}

}  // namespace

void writeJacobianFigure(const experiments::JacobianConsistency& c, const std::string& path) {
  plot::Figure figure(3, 2, 540, 440);
  figure.title("Fig. 12: Jacobian consistency over the workspace (side view of the tip positions)");
  const char* names[] = {"image J_s", "physical angular", "physical linear"};
  for (int k = 0; k < experiments::kJacobianKinds; ++k) {
    colouredSideView(figure, k, 0, std::string(names[k]) + ": direction error (Eq. 49)", "direction error [deg]", c, 60.0,
                     directionError, k);
    colouredSideView(figure, k, 1, std::string(names[k]) + ": magnitude (Eq. 48)", "mean|J| / mean|J0|", c, 1.0,
                     magnitudeRatio, k);
  }
  figure.save(path);
}

void writeCurvatureFigure(const std::vector<experiments::GrowthTrial>& trials, const std::vector<CurvatureCurve>& curves,
                          double p_max_kpa, const std::string& path) {
  std::vector<CurvatureSample> measured;
  for (const auto& t : trials) measured.push_back({t.pressure_kpa, t.fit.curvature_per_m});
  writeCurvatureFigure(measured, "growth trials (simulated robot)", curves, p_max_kpa, path);
}

void writeCurvatureFigure(const std::vector<CurvatureSample>& measured, const std::string& measured_label,
                          const std::vector<CurvatureCurve>& curves, double p_max_kpa, const std::string& path) {
  const std::vector<double> p = linspace(0.0, p_max_kpa, 60);
  plot::Figure figure(1, 1, 900, 520);
  plot::Panel& panel = figure.panel(0, 0, "Fig. 14: curvature against sPAM pressure (Eq. 52)", "sPAM pressure [kPa]",
                                    "curvature [1/m]");
  for (const CurvatureCurve& c : curves) {
    std::vector<double> kappa;
    for (double x : p) kappa.push_back(c.k.curvatureAt(x));
    panel.line(p, kappa, {c.label});
  }
  std::vector<double> measured_p, measured_kappa;
  for (const CurvatureSample& m : measured) {
    measured_p.push_back(m.pressure_kpa);
    measured_kappa.push_back(m.curvature_per_m);
  }
  panel.points(measured_p, measured_kappa, measured_label, 7, 6.0);
  figure.save(path);
}

void writeGrowthFigure(const std::vector<experiments::GrowthTrial>& trials, const std::string& path,
                       const std::string& measured_label) {
  plot::Figure figure(1, 1, 900, 520);
  plot::Panel& panel = figure.panel(0, 0, "Fig. 15: tip deflection against length at constant pressure",
                                    "backbone length [m]", "deflection from the straight line [m]");
  for (std::size_t i = 0; i < trials.size(); ++i) {
    std::vector<double> s, measured, fitted;
    for (const auto& q : trials[i].points) {
      s.push_back(q.length_m);
      measured.push_back(q.p_m.y());
      fitted.push_back(constantCurvatureTip(trials[i].fit.curvature_per_m, q.length_m).y());
    }
    char pressure[32];
    std::snprintf(pressure, sizeof pressure, "%.2f kPa", trials[i].pressure_kpa);
    const int colour = static_cast<int>(i % 7);
    panel.points(s, measured, std::string(pressure) + ": " + measured_label, colour, 4.0);
    panel.line(s, fitted, {std::string(pressure) + ": constant curvature fit", colour, true});
  }
  figure.save(path);
}

void writeBodeFigure(const std::vector<BodeCurve>& curves, const std::string& path) {
  plot::Figure figure(2, 1, 900, 400);
  figure.title("Fig. 16: frequency response of the bend to sPAM pressure");
  plot::Panel& mag = figure.panel(0, 0, "magnitude ratio", "frequency [Hz]", "magnitude ratio");
  plot::Panel& phase = figure.panel(1, 0, "phase lag", "frequency [Hz]", "phase lag [deg]");
  mag.logX().logY();
  phase.logX();
  for (std::size_t i = 0; i < curves.size(); ++i) {
    std::vector<double> f, m, lag;
    for (const auto& p : curves[i].points) {
      f.push_back(p.frequency_hz);
      m.push_back(p.magnitude);
      lag.push_back(p.phase_lag_deg);
    }
    const int colour = static_cast<int>(i % 7);
    char cutoff[48];
    std::snprintf(cutoff, sizeof cutoff, "%s cutoff %.3g Hz", curves[i].label.c_str(), curves[i].cutoff_hz);
    mag.line(f, m, {curves[i].label, colour});
    mag.points({curves[i].cutoff_hz}, {1.0 / std::sqrt(2.0)}, cutoff, colour, 7.0);
    phase.line(f, lag, {curves[i].label, colour});
  }
  mag.hline(1.0 / std::sqrt(2.0), "-3 dB (1/sqrt 2)");
  figure.save(path);
}

void writeClosedLoopFigure(const experiments::ClosedLoopRun& run, const std::vector<Eigen::Vector3d>& targets_Base,
                           const std::string& title, const std::string& path) {
  const experiments::ClosedLoopTrace& t = run.trace;
  std::vector<double> p[3], z, x, y;
  for (std::size_t k = 0; k < t.t_s.size(); ++k) {
    for (int i = 0; i < 3; ++i) p[i].push_back(t.pressure_kpa[k][i]);
    z.push_back(t.p_BaseTip_Base[k].z());
    x.push_back(t.p_BaseTip_Base[k].x());
    y.push_back(t.p_BaseTip_Base[k].y());
  }
  plot::Figure figure(3, 1, 900, 340);
  figure.title(title);
  plot::Panel& error = figure.panel(0, 0, "true angle between the optical axis and the target (from the end of the start-up calibration)",
                                    "time [s]", "error [deg]");
  std::vector<double> error_deg = t.error_deg;  // no target engaged (none designated yet): a gap, not 0 deg
  for (std::size_t k = 0; k < error_deg.size(); ++k) {
    if (t.designated[k] < 0) error_deg[k] = NAN;
  }
  error.line(t.t_s, error_deg, {"true angular error", 0});
  const double band = experiments::kSettleFraction * run.step.initial_error_deg;
  error.hline(band, "5 % of the step");
  error.vline(run.step.step_at_s, "step", 7);
  for (const experiments::TargetPass& pass : experiments::targetPasses(t)) {
    char label[96];
    std::snprintf(label, sizeof label, "tip passed target %d (closest %.1f cm)", pass.target, 100.0 * pass.distance_m);
    error.vline(pass.t_s, label, 3);
  }
  plot::Panel& pressure = figure.panel(1, 0, "chamber pressures", "time [s]", "pressure [kPa]");
  for (int i = 0; i < 3; ++i) pressure.line(t.t_s, p[i], {"sPAM " + std::to_string(i + 1), i});
  std::vector<double> tz, tx, ty;
  for (const Eigen::Vector3d& q : targets_Base) {
    tz.push_back(q.z());
    tx.push_back(q.x());
    ty.push_back(q.y());
  }
  plot::Panel& path_panel = figure.panel(2, 0, "true tip path", "base z [m]", "lateral [m]");
  path_panel.line(z, x, {"tip base x", 0});
  path_panel.line(z, y, {"tip base y", 2});
  if (!tz.empty()) {
    path_panel.points(tz, tx, "targets: base x", 0, 8.0, "x");
    path_panel.points(tz, ty, "targets: base y", 2, 8.0, "+");
  }
  figure.save(path);
}

void writeCalibrationFigure(const experiments::ModelAccuracy& m, const std::string& path) {
  std::vector<double> before = m.before.errors_m, after = m.after.errors_m, left_before, left_after;
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  for (std::size_t j = 0; j < before.size(); ++j) left_before.push_back(j - 0.4);
  for (std::size_t j = 0; j < after.size(); ++j) left_after.push_back(static_cast<double>(j));
  for (double& e : before) e *= 100.0;
  for (double& e : after) e *= 100.0;
  plot::Figure figure(1, 1, 900, 460);
  plot::Panel& panel = figure.panel(0, 0, "Sec. V-A: tip error per sample, sorted", "sample (sorted by error)", "tip error [cm]");
  panel.bars(left_before, before, 0.4, "nominal model", plot::kGrey);
  panel.bars(left_after, after, 0.4, "calibrated model", 0);
  figure.save(path);
}

void writeSpinFigure(const experiments::SpinRun& run, const std::string& path) {
  const experiments::SpinRunTrace& t = run.trace;
  plot::Figure figure(2, 1, 900, 380);
  plot::Panel& beta = figure.panel(0, 0, "camera spin about the optical axis", "time [s]", "beta [deg]");
  beta.line(t.t_s, t.eq50_deg, {"Eq. 50", 1});
  beta.line(t.t_s, t.model_aided_deg, {"model-aided", 0});
  beta.line(t.t_s, t.true_beta_deg, {"true", 7, true, 1.0});
  figure.panel(1, 0, "true bend angle of the tip", "time [s]", "bend [deg]").line(t.t_s, t.bend_deg, {"", 2});
  figure.save(path);
}

}  // namespace vine::tools
