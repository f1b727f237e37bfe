#include "run_plots.hpp"

#include "vine/bus/typed_channel.hpp"
#include "vine/plot/figure.hpp"

namespace vine::cli {
namespace {

struct Series {
  std::vector<double> t, v;
  void add(double time, double value) {
    t.push_back(time);
    v.push_back(value);
  }
};

plot::Range rangeOf(const std::vector<const Series*>& all, bool use_t) {
  plot::Range r;
  for (const Series* s : all) {
    for (double x : use_t ? s->t : s->v) r.include(x);
  }
  return r;
}

void linePlot(const std::string& path, const std::string& title, const std::string& y_label,
              const std::vector<std::pair<const Series*, cv::Scalar>>& lines) {
  std::vector<const Series*> all;
  for (const auto& l : lines) all.push_back(l.first);
  plot::Range y = rangeOf(all, false);
  y.include(0.0);
  plot::Figure figure(1, 1, 900, 420);
  plot::Panel panel = figure.panel(0, 0, title, "time [s]", y_label, rangeOf(all, true), y);
  for (const auto& [series, colour] : lines) panel.line(series->t, series->v, colour, 2);
  figure.save(path);
}

}  // namespace

std::vector<std::string> writeRunPlots(const std::vector<nodes::RecordedMessage>& messages, const std::string& dir) {
  Series angular, pixel, set[3], measured[3], tip_x, tip_y, tip_z;
  bus::ChannelCounters ignored;
  const double t0 = messages.empty() ? 0.0 : messages.front().utime * 1e-6;
  for (const nodes::RecordedMessage& m : messages) {
    const double t = m.utime * 1e-6 - t0;
    if (m.channel == bus::channels::kServoStatus) {
      if (auto s = bus::decodeChecked<vine_lcm::servo_status_t>(m.bytes.data(), m.bytes.size(), ignored)) {
        angular.add(t, s->angular_error_deg);
        pixel.add(t, s->pixel_error_px);
      }
    } else if (m.channel == bus::channels::kPressureState) {
      if (auto s = bus::decodeChecked<vine_lcm::pressure_state_t>(m.bytes.data(), m.bytes.size(), ignored)) {
        for (int i = 0; i < 3; ++i) {
          set[i].add(t, s->setpoint_spam_pressure_kpa[i]);
          measured[i].add(t, s->measured_spam_pressure_kpa[i]);
        }
      }
    } else if (m.channel == bus::channels::kSimTruth) {
      if (auto s = bus::decodeChecked<vine_lcm::sim_truth_t>(m.bytes.data(), m.bytes.size(), ignored)) {
        tip_x.add(s->tip_position_m[2], s->tip_position_m[0]);  // (base z, base x)
        tip_y.add(s->tip_position_m[2], s->tip_position_m[1]);
      }
    }
  }
  std::vector<std::string> written;
  const cv::Scalar colours[3] = {{200, 80, 30}, {40, 160, 40}, {30, 60, 200}};
  if (!angular.t.empty()) {
    linePlot(dir + "/angular_error.png", "angle between the optical axis and the target", "error [deg]",
             {{&angular, colours[2]}});
    linePlot(dir + "/pixel_error.png", "pixel error", "error [px]", {{&pixel, colours[0]}});
    written.push_back(dir + "/angular_error.png");
    written.push_back(dir + "/pixel_error.png");
  }
  if (!set[0].t.empty()) {
    std::vector<std::pair<const Series*, cv::Scalar>> lines;
    for (int i = 0; i < 3; ++i) {
      lines.push_back({&set[i], colours[i] * 0.6});
      lines.push_back({&measured[i], colours[i]});
    }
    linePlot(dir + "/pressures.png", "sPAM pressures: set-point (dark) and measured (light), sPAM 1 blue, 2 green, 3 red",
             "pressure [kPa]", lines);
    written.push_back(dir + "/pressures.png");
  }
  if (!tip_x.t.empty()) {
    linePlot(dir + "/tip_path.png", "true tip path: base x (blue) and base y (green) against base z", "lateral [m]",
             {{&tip_x, colours[0]}, {&tip_y, colours[1]}});
    written.push_back(dir + "/tip_path.png");
  }
  return written;
}

}  // namespace vine::cli
