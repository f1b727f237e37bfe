#include "report_figures.hpp"

#include <algorithm>
#include <cmath>

#include "vine/plot/figure.hpp"

namespace vine::cli {
namespace {

const cv::Scalar kColours[] = {{200, 80, 30}, {40, 160, 40}, {30, 60, 200}, {150, 40, 150}, {20, 20, 20}};
const char* const kColourNames[] = {"blue", "green", "red", "purple", "black"};
const cv::Scalar kGrey{150, 150, 150};
constexpr std::size_t kMaxScatterPoints = 8000;

// "a (blue), b (green), ..." for curves drawn in kColours order.
std::string legendOf(const std::vector<std::string>& labels) {
  std::string legend;
  for (std::size_t i = 0; i < labels.size(); ++i) legend += (i ? ", " : "") + labels[i] + " (" + kColourNames[i % 5] + ")";
  return legend;
}

plot::Range rangeOf(std::initializer_list<const std::vector<double>*> series, bool with_zero = false) {
  plot::Range r;
  for (const std::vector<double>* s : series) {
    for (double v : *s) {
      if (std::isfinite(v)) r.include(v);
    }
  }
  if (with_zero) r.include(0.0);
  if (!r.valid()) {  // one value or none
    const double base = std::isfinite(r.min) ? r.min : 0.0;
    r.include(base);
    r.include(base + 1.0);
  }
  const double margin = 0.04 * (r.max - r.min);  // points on the edge stay visible
  r.include(r.min - margin);
  r.include(r.max + margin);
  return r;
}

// Side view (base x against base z) of the samples coloured by value / scale.
void colouredSideView(plot::Figure& figure, int row, int col, const std::string& title,
                      const experiments::JacobianConsistency& c, double scale,
                      double (*value)(const experiments::ConsistencySample&, int), int kind) {
  plot::Range x, z;
  for (const auto& s : c.samples) {
    x.include(s.p_BaseTip_Base.x());
    z.include(s.p_BaseTip_Base.z());
  }
  plot::Panel panel = figure.panel(row, col, title, "base x [m]", "base z [m]", x, z, true);
  const std::size_t stride = 1 + c.samples.size() / kMaxScatterPoints;  // a readable, small PNG
  for (std::size_t k = 0; k < c.samples.size(); k += stride) {
    const experiments::ConsistencySample& s = c.samples[k];
    panel.scatter(s.p_BaseTip_Base.x(), s.p_BaseTip_Base.z(), plot::colormap(std::min(1.0, value(s, kind) / scale)), 1);
  }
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
  const char* names[] = {"image J_s", "physical angular", "physical linear"};
  for (int k = 0; k < experiments::kJacobianKinds; ++k) {
    colouredSideView(figure, k, 0, std::string(names[k]) + ": direction (Eq. 49), colour 0-60 deg", c, 60.0,
                     directionError, k);
    colouredSideView(figure, k, 1, std::string(names[k]) + ": mean|J| / mean|J0|, colour 0-1", c, 1.0,
                     magnitudeRatio, k);
  }
  figure.save(path);
}

void writeCurvatureFigure(const std::vector<experiments::GrowthTrial>& trials, const std::vector<CurvatureCurve>& curves,
                          double p_max_kpa, const std::string& path) {
  const std::vector<double> p = linspace(0.0, p_max_kpa, 60);
  std::vector<std::vector<double>> kappa;
  for (const CurvatureCurve& c : curves) {
    kappa.emplace_back();
    for (double x : p) kappa.back().push_back(c.k.curvatureAt(x));  // Eq. 52
  }
  std::vector<double> measured_p, measured_kappa;
  for (const auto& t : trials) {
    measured_p.push_back(t.pressure_kpa);
    measured_kappa.push_back(t.fit.curvature_per_m);
  }
  plot::Range y = rangeOf({&measured_kappa}, true);
  for (const auto& k : kappa) {
    for (double v : k) y.include(v);
  }
  std::vector<std::string> labels;
  for (const CurvatureCurve& c : curves) labels.push_back(c.label);
  plot::Figure figure(1, 1, 900, 520);
  plot::Panel panel = figure.panel(0, 0, "Fig. 14: curvature vs pressure: " + legendOf(labels) + "; dots: growth trials",
                                   "sPAM pressure [kPa]", "curvature [1/m]", rangeOf({&p}), y);
  for (std::size_t i = 0; i < kappa.size(); ++i) panel.line(p, kappa[i], kColours[i % 5], 2);
  for (std::size_t i = 0; i < measured_p.size(); ++i) panel.scatter(measured_p[i], measured_kappa[i], kColours[4], 6);
  figure.save(path);
}

void writeGrowthFigure(const std::vector<experiments::GrowthTrial>& trials, const std::string& path) {
  plot::Range x, y;
  for (const auto& t : trials) {
    for (const auto& q : t.points) {
      x.include(q.length_m);
      y.include(q.p_m.y());
    }
  }
  y.include(0.0);
  plot::Figure figure(1, 1, 900, 520);
  plot::Panel panel = figure.panel(0, 0, "Fig. 15: tip deflection vs length (dots: simulated robot, lines: constant curvature)",
                                   "backbone length [m]", "deflection from the straight line [m]", x, y);
  for (std::size_t i = 0; i < trials.size(); ++i) {
    std::vector<double> s, d;
    for (const auto& q : trials[i].points) {
      panel.scatter(q.length_m, q.p_m.y(), kColours[i % 5], 3);
      s.push_back(q.length_m);
      d.push_back(constantCurvatureTip(trials[i].fit.curvature_per_m, q.length_m).y());
    }
    panel.line(s, d, kColours[i % 5] * 0.7, 2);
    const std::size_t at = s.size() * 3 / 4;  // label inside the frame
    if (!s.empty()) panel.text(s[at], d[at] + 0.06 * (y.max - y.min), std::to_string(trials[i].pressure_kpa).substr(0, 4) + " kPa", kColours[i % 5]);
  }
  figure.save(path);
}

void writeBodeFigure(const std::vector<BodeCurve>& curves, const std::string& path) {
  std::vector<std::vector<double>> f, m, lag;
  plot::Range fr, mr, lr;
  for (const BodeCurve& c : curves) {
    f.emplace_back();
    m.emplace_back();
    lag.emplace_back();
    for (const auto& p : c.points) {
      f.back().push_back(std::log10(p.frequency_hz));
      m.back().push_back(p.magnitude);
      lag.back().push_back(p.phase_lag_deg);
      fr.include(f.back().back());
      mr.include(p.magnitude);
      lr.include(p.phase_lag_deg);
    }
  }
  mr.include(0.0);
  lr.include(0.0);
  lr.include(90.0);
  std::vector<std::string> labels;
  for (const BodeCurve& c : curves) labels.push_back(c.label);
  plot::Figure figure(2, 1, 900, 400);
  plot::Panel mag = figure.panel(0, 0, "Fig. 16: magnitude ratio, " + legendOf(labels) + "; circles: cutoff",
                                 "log10 frequency [Hz]", "magnitude ratio", fr, mr);
  plot::Panel phase = figure.panel(1, 0, "phase lag", "log10 frequency [Hz]", "lag [deg]", fr, lr);
  for (std::size_t i = 0; i < curves.size(); ++i) {
    mag.line(f[i], m[i], kColours[i % 5], 2);
    phase.line(f[i], lag[i], kColours[i % 5], 2);
    mag.scatter(std::log10(curves[i].cutoff_hz), 1.0 / std::sqrt(2.0), kColours[i % 5], 6);
  }
  mag.line({fr.min, fr.max}, {1.0 / std::sqrt(2.0), 1.0 / std::sqrt(2.0)}, kGrey, 1);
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
  const plot::Range time = rangeOf({&t.t_s});
  plot::Panel error = figure.panel(0, 0, title + ": true angle to the target (grey: 5% of the step)", "time [s]",
                                   "error [deg]", time, rangeOf({&t.error_deg}, true));
  error.line(t.t_s, t.error_deg, kColours[2], 2);
  const double band = experiments::kSettleFraction * run.step.initial_error_deg;
  error.line({run.step.step_at_s, time.max}, {band, band}, kGrey, 1);
  error.line({run.step.step_at_s + 2.0, run.step.step_at_s + 2.0}, {0.0, run.step.initial_error_deg}, kGrey, 1);
  plot::Panel pressure = figure.panel(1, 0, "chamber pressures: sPAM 1 blue, 2 green, 3 red", "time [s]", "pressure [kPa]",
                                      time, rangeOf({&p[0], &p[1], &p[2]}, true));
  for (int i = 0; i < 3; ++i) pressure.line(t.t_s, p[i], kColours[i], 2);
  std::vector<double> tz, txy;
  for (const Eigen::Vector3d& q : targets_Base) {
    tz.push_back(q.z());
    txy.push_back(q.x());
    txy.push_back(q.y());
  }
  plot::Range zr = rangeOf({&z, &tz}, true), lr = rangeOf({&x, &y, &txy}, true);
  plot::Panel path_panel = figure.panel(2, 0, "true tip: base x (blue), base y (green) vs base z; targets: black x, grey y",
                                        "base z [m]", "lateral [m]", zr, lr);
  path_panel.line(z, x, kColours[0], 2);
  path_panel.line(z, y, kColours[1], 2);
  for (const Eigen::Vector3d& q : targets_Base) {
    path_panel.scatter(q.z(), q.x(), kColours[4], 6);
    path_panel.scatter(q.z(), q.y(), kGrey, 6);
  }
  figure.save(path);
}

void writeCalibrationFigure(const experiments::ModelAccuracy& m, const std::string& path) {
  std::vector<double> before = m.before.errors_m, after = m.after.errors_m, index;
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  for (std::size_t j = 0; j < before.size(); ++j) index.push_back(static_cast<double>(j));
  for (double& e : before) e *= 100.0;
  for (double& e : after) e *= 100.0;
  plot::Figure figure(1, 1, 900, 460);
  plot::Panel panel = figure.panel(0, 0, "Sec. V-A: tip error per sample, sorted: nominal model (grey), calibrated (blue)",
                                   "sample (sorted by error)", "tip error [cm]", rangeOf({&index}), rangeOf({&before, &after}, true));
  for (std::size_t j = 0; j < index.size(); ++j) {
    panel.bar(j - 0.4, j, before[j], kGrey);
    panel.bar(j, j + 0.4, after[j], kColours[0]);
  }
  figure.save(path);
}

void writeSpinFigure(const experiments::SpinRun& run, const std::string& path) {
  const experiments::SpinRunTrace& t = run.trace;
  plot::Figure figure(2, 1, 900, 380);
  const plot::Range time = rangeOf({&t.t_s});
  plot::Panel beta = figure.panel(0, 0, "camera spin beta: true (black), Eq. 50 (red), model-aided (blue)", "time [s]",
                                  "beta [deg]", time, rangeOf({&t.true_beta_deg, &t.eq50_deg, &t.model_aided_deg}, true));
  beta.line(t.t_s, t.eq50_deg, kColours[2], 2);
  beta.line(t.t_s, t.model_aided_deg, kColours[0], 2);
  beta.line(t.t_s, t.true_beta_deg, kColours[4], 1);
  plot::Panel bend = figure.panel(1, 0, "true bend angle of the tip", "time [s]", "bend [deg]", time, rangeOf({&t.bend_deg}, true));
  bend.line(t.t_s, t.bend_deg, kColours[1], 2);
  figure.save(path);
}

}  // namespace vine::cli
