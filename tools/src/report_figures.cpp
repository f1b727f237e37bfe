#include "vine/tools/report_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vine/plot/figure.hpp"

namespace vine::tools {
namespace {

constexpr std::size_t kMaxScatterPoints = 8000;

// A view of the tip positions coloured by value, as in Fig. 12 and as `vine plot`'s tip path
// (base z, the growth direction, to the right): from the side (base y, vertical when the robot
// grows horizontally as in the shipped scenarios and the paper) or from above (base x, the
// horizontal lateral axis). The points nearest the viewer are drawn last (depth: base -x for
// the side view, base -y, up, for the view from above), so each view shows what it would see.
enum class View { kSide, kAbove };

void colouredView(plot::Figure& figure, int row, int col, View view, const std::string& title,
                  const std::string& bar_label, const experiments::JacobianConsistency& c, double scale,
                  double (*value)(const experiments::ConsistencySample&, int), int kind) {
  const int vertical_axis = view == View::kSide ? 1 : 0;
  auto nearness = [view](const Eigen::Vector3d& p) { return view == View::kSide ? -p.x() : -p.y(); };
  std::vector<const experiments::ConsistencySample*> shown;
  const std::size_t stride = 1 + c.samples.size() / kMaxScatterPoints;  // a readable, small figure
  for (std::size_t k = 0; k < c.samples.size(); k += stride) shown.push_back(&c.samples[k]);
  std::stable_sort(shown.begin(), shown.end(), [&](const auto* a, const auto* b) {
    return nearness(a->p_BaseTip_Base) < nearness(b->p_BaseTip_Base);
  });
  std::vector<double> z, vertical, v;
  for (const experiments::ConsistencySample* s : shown) {
    z.push_back(s->p_BaseTip_Base.z());
    vertical.push_back(s->p_BaseTip_Base[vertical_axis]);
    v.push_back(value(*s, kind));
  }
  const std::string group = std::to_string(row) + ":" + bar_label;  // the two views of one quantity share a bar
  figure.panel(row, col, title, "base z [m]", view == View::kSide ? "base y [m]" : "base x [m]", {}, {}, true)
      .colouredPoints(z, vertical, v, bar_label, 0.0, scale, 3.0, group);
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
  // Per row one Jacobian as the paper's Fig. 12 shows the image one: (a) direction from the side,
  // (b) from above, (c) magnitude from the side, (d) from above; each pair with one colour bar.
  plot::Figure figure(3, 4, 430, 400);
  figure.title("Fig. 12: Jacobian consistency over the workspace (tip positions from the side and from above)");
  const char* names[] = {"image J_s", "physical angular", "physical linear"};
  for (int k = 0; k < experiments::kJacobianKinds; ++k) {
    const std::string name = names[k];
    const std::string direction = "direction error, Eq. 49 [deg]", magnitude = "mean|J| / mean|J0| [-]";
    colouredView(figure, k, 0, View::kSide, name + ": (a) direction, side", direction, c, 90.0, directionError, k);
    colouredView(figure, k, 1, View::kAbove, name + ": (b) direction, above", direction, c, 90.0, directionError, k);
    colouredView(figure, k, 2, View::kSide, name + ": (c) magnitude, side", magnitude, c, 1.0, magnitudeRatio, k);
    colouredView(figure, k, 3, View::kAbove, name + ": (d) magnitude, above", magnitude, c, 1.0, magnitudeRatio, k);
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
  plot::Panel& mag = figure.panel(0, 0, "curvature amplitude (half peak-to-peak) over the static one", "frequency [Hz]",
                                  "magnitude ratio [-]");
  plot::Panel& phase = figure.panel(1, 0, "phase lag of the curvature", "frequency [Hz]", "phase lag [deg]");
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
    char label[64];
    std::snprintf(label, sizeof label, "%s long: cutoff %.3g Hz", curves[i].label.c_str(), curves[i].cutoff_hz);
    mag.line(f, m, {label, colour});
    mag.points({curves[i].cutoff_hz}, {1.0 / std::sqrt(2.0)}, "", colour, 7.0);  // the cutoff, on the -3 dB line
    phase.line(f, lag, {curves[i].label + " long", colour});
  }
  mag.hline(1.0 / std::sqrt(2.0), "-3 dB (1/sqrt 2): cutoff (dots)");
  phase.hline(45.0, "45 deg (a first-order lag's cutoff)");
  figure.save(path);
}

std::vector<Eigen::Vector3d> targetsInView(const std::vector<Eigen::Vector3d>& path_Base,
                                           const std::vector<Eigen::Vector3d>& targets_Base, std::string& far) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(HUGE_VAL), hi = -lo;
  for (const Eigen::Vector3d& p : path_Base) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double margin_m = std::max(0.1, (hi - lo).norm());
  std::vector<Eigen::Vector3d> near;
  for (std::size_t k = 0; k < targets_Base.size(); ++k) {
    const Eigen::Vector3d& q = targets_Base[k];
    const double outside_m = (q - q.cwiseMax(lo).cwiseMin(hi)).norm();  // from the path's bounding box
    if (path_Base.empty() || outside_m <= margin_m) {
      near.push_back(q);
      continue;
    }
    char text[80];
    std::snprintf(text, sizeof text, "%starget %zu at base z %.2f m", far.empty() ? "" : ", ", k, q.z());
    far += text;
  }
  return near;
}

namespace {

/// One view of the tip's path (base z across, base x or y up) with the targets in view.
void tipPathView(plot::Panel& panel, const std::vector<Eigen::Vector3d>& path_Base,
                 const std::vector<Eigen::Vector3d>& targets_Base, int lateral_axis, int colour) {
  std::vector<double> z, lateral, tz, tlateral;
  for (const Eigen::Vector3d& p : path_Base) z.push_back(p.z()), lateral.push_back(p[lateral_axis]);
  for (const Eigen::Vector3d& q : targets_Base) tz.push_back(q.z()), tlateral.push_back(q[lateral_axis]);
  panel.line(z, lateral, {"tip", colour});
  if (!z.empty()) panel.points({z.front()}, {lateral.front()}, "start", 7, 6.0, "o");
  if (!tz.empty()) panel.points(tz, tlateral, "targets", 1, 9.0, "x");
}

}  // namespace

void writeClosedLoopFigure(const experiments::ClosedLoopRun& run, const std::vector<Eigen::Vector3d>& targets_Base,
                           const std::string& title, const std::string& path) {
  const experiments::ClosedLoopTrace& t = run.trace;
  std::vector<double> p[3];
  for (std::size_t k = 0; k < t.t_s.size(); ++k) {
    for (int i = 0; i < 3; ++i) p[i].push_back(t.pressure_kpa[k][i]);
  }
  // Time in the layout of `vine plot` (left), the tip's path in its two views (right).
  plot::Figure figure(2, 2, 620, 400);
  figure.title(title);
  const std::string time_label = "time since the start-up calibration [s]";
  plot::Panel& error = figure.panel(0, 0, "true angle between the optical axis and the target", time_label,
                                    "angular error [deg]");
  std::vector<double> error_deg = t.error_deg;  // no target engaged (none designated yet): a gap, not 0 deg
  for (std::size_t k = 0; k < error_deg.size(); ++k) {
    if (t.designated[k] < 0) error_deg[k] = NAN;
  }
  error.line(t.t_s, error_deg, {"true angular error", 0});
  const double band = experiments::kSettleFraction * run.step.initial_error_deg;
  error.hline(band, "5 % of the step");
  error.vline(run.step.step_at_s, "step: last target engaged", 7);
  for (const experiments::TargetPass& pass : experiments::targetPasses(t)) {
    char label[96];
    std::snprintf(label, sizeof label, "tip passed target %d (closest %.1f cm)", pass.target, 100.0 * pass.distance_m);
    error.vline(pass.t_s, label, 3);
  }
  plot::Panel& pressure = figure.panel(1, 0, "sPAM pressures (in the chambers)", time_label, "pressure [kPa]");
  for (int i = 0; i < 3; ++i) pressure.line(t.t_s, p[i], {"sPAM " + std::to_string(i + 1), i});
  std::string far;
  const std::vector<Eigen::Vector3d> near = targetsInView(t.p_BaseTip_Base, targets_Base, far);
  const std::string beyond = far.empty() ? "" : " (beyond the view: " + far + ")";
  tipPathView(figure.panel(0, 1, "true tip path, top view" + beyond, "base z [m]", "base x [m]", {}, {}, true),
              t.p_BaseTip_Base, near, 0, 0);
  tipPathView(figure.panel(1, 1, "true tip path, side view", "base z [m]", "base y [m]", {}, {}, true),
              t.p_BaseTip_Base, near, 1, 2);
  figure.save(path);
}

namespace {

/// The share of the errors at or below each error (an empirical distribution), in cm and %.
void errorDistribution(plot::Panel& panel, std::vector<double> errors_m, const std::string& name, int colour) {
  std::sort(errors_m.begin(), errors_m.end());
  std::vector<double> cm{0.0}, share{0.0};
  for (std::size_t j = 0; j < errors_m.size(); ++j) {
    cm.push_back(100.0 * errors_m[j]), share.push_back(100.0 * j / errors_m.size());  // a step at each error
    cm.push_back(100.0 * errors_m[j]), share.push_back(100.0 * (j + 1) / errors_m.size());
  }
  const experiments::ErrorStats stats = experiments::errorStats(errors_m);
  char label[96];
  std::snprintf(label, sizeof label, "%s: mean %.1f cm, max %.1f cm", name.c_str(), 100.0 * stats.mean_m,
                100.0 * stats.max_m);
  panel.line(cm, share, {label, colour});
}

}  // namespace

void writeCalibrationFigure(const experiments::ModelAccuracy& m, const std::string& path) {
  plot::Figure figure(1, 1, 900, 460);
  plot::Panel& panel = figure.panel(0, 0, "Sec. V-A: tip error of the model at the measured triples (Fig. 13)",
                                    "tip error, model against tracker [cm]", "samples with a smaller error [%]");
  errorDistribution(panel, m.before.errors_m, "nominal model", plot::kGrey);
  errorDistribution(panel, m.after.errors_m, "calibrated model", 0);
  figure.save(path);
}

void writeSpinFigure(const experiments::SpinRun& run, const std::string& path) {
  const experiments::SpinRunTrace& t = run.trace;
  plot::Figure figure(2, 1, 900, 380);
  figure.title("Sec. IV-D.2: camera spin estimates on a bending, spinning run");
  plot::Panel& beta = figure.panel(0, 0, "camera spin about the optical axis (beta)", "time [s]", "beta [deg]");
  beta.line(t.t_s, t.eq50_deg, {"Eq. 50", 0});  // the colours of `vine plot`'s beta figure
  beta.line(t.t_s, t.model_aided_deg, {"model-aided", 1});
  beta.line(t.t_s, t.true_beta_deg, {"true (simulator)", 7, true, 1.0});
  figure.panel(1, 0, "true bend angle of the tip", "time [s]", "bend [deg]").line(t.t_s, t.bend_deg, {"", 2});
  figure.save(path);
}

}  // namespace vine::tools
