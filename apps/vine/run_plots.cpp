#include "run_plots.hpp"

#include <opencv2/imgproc.hpp>

#include "vine/plot/figure.hpp"

namespace vine::cli {
namespace {

const cv::Scalar kColours[3] = {{200, 80, 30}, {40, 160, 40}, {30, 60, 200}};
const cv::Scalar kPurple{150, 40, 150};

plot::Range rangeOf(const std::vector<const Series*>& all, bool use_t) {
  plot::Range r;
  for (const Series* s : all) {
    for (double x : use_t ? s->t : s->v) r.include(x);
  }
  return r;
}

using Lines = std::vector<std::pair<const Series*, cv::Scalar>>;

void drawLines(plot::Panel& panel, const Lines& lines) {
  for (const auto& [series, colour] : lines) panel.line(series->t, series->v, colour, 2);
}

void linePlot(const std::string& path, const std::string& title, const std::string& y_label, const Lines& lines) {
  std::vector<const Series*> all;
  for (const auto& l : lines) all.push_back(l.first);
  plot::Range y = rangeOf(all, false);
  y.include(0.0);
  plot::Figure figure(1, 1, 900, 420);
  plot::Panel panel = figure.panel(0, 0, title, "time [s]", y_label, rangeOf(all, true), y);
  drawLines(panel, lines);
  figure.save(path);
}

bool anyData(const Series* series, int n) {
  for (int i = 0; i < n; ++i) {
    if (!series[i].t.empty()) return true;
  }
  return false;
}

}  // namespace

RunPlots::RunPlots(int camera_width_px, int camera_height_px)
    : camera_width_px_(camera_width_px), camera_height_px_(camera_height_px) {}

bool RunPlots::wants(const std::string& channel) const {
  return channel != bus::channels::kCamera || frame_.empty();
}

void RunPlots::add(std::int64_t utime, const std::string& channel, const std::uint8_t* data, std::size_t size) {
  namespace ch = bus::channels;
  if (!have_t0_) {
    have_t0_ = true;
    t0_s_ = utime * 1e-6;
  }
  const double t = utime * 1e-6 - t0_s_;
  if (channel == ch::kServoStatus) {
    if (auto s = bus::decodeChecked<vine_lcm::servo_status_t>(data, size, counters_)) addStatus(t, *s);
  } else if (channel == ch::kPressureState) {
    if (auto s = bus::decodeChecked<vine_lcm::pressure_state_t>(data, size, counters_)) {
      for (int i = 0; i < 3; ++i) {
        setpoint_[i].add(t, s->setpoint_spam_pressure_kpa[i]);
        measured_[i].add(t, s->measured_spam_pressure_kpa[i]);
      }
    }
  } else if (channel == ch::kSimTruth) {
    if (auto s = bus::decodeChecked<vine_lcm::sim_truth_t>(data, size, counters_)) addTruth(t, *s);
  } else if (channel == ch::kFeature) {
    if (auto f = bus::decodeChecked<vine_lcm::image_feature_t>(data, size, counters_); f && f->valid) {
      track_px_.emplace_back(f->pixel_uv[0], f->pixel_uv[1]);
    }
  } else if (channel == ch::kCamera && frame_.empty()) {
    if (auto image = bus::decodeChecked<vine_lcm::camera_image_t>(data, size, counters_)) addFrame(*image);
  }
}

void RunPlots::addStatus(double t, const vine_lcm::servo_status_t& s) {
  angular_.add(t, s.angular_error_deg);
  pixel_.add(t, s.pixel_error_px);
  if (s.beta_estimator >= 1 && s.beta_estimator <= 3) beta_[s.beta_estimator].add(t, s.beta_rad);
}

void RunPlots::addTruth(double t, const vine_lcm::sim_truth_t& s) {
  beta_truth_.add(t, s.beta_rad);
  tip_x_.add(s.tip_position_m[2], s.tip_position_m[0]);  // (base z, base x)
  tip_y_.add(s.tip_position_m[2], s.tip_position_m[1]);
}

void RunPlots::addFrame(const vine_lcm::camera_image_t& image) {
  const cv::Mat wrapped(image.height, image.width, image.channels == 1 ? CV_8UC1 : CV_8UC3,
                        const_cast<std::uint8_t*>(image.data.data()));
  if (image.channels == 1) {
    cv::cvtColor(wrapped, frame_, cv::COLOR_GRAY2BGR);
  } else {
    frame_ = wrapped.clone();
  }
}

std::string RunPlots::writeCameraView(const std::string& dir) const {
  const int width = frame_.empty() ? camera_width_px_ : frame_.cols;
  const int height = frame_.empty() ? camera_height_px_ : frame_.rows;
  plot::Figure figure(1, 1, width, height);
  cv::Mat& canvas = figure.image();
  if (frame_.empty()) {
    canvas.setTo(cv::Scalar(40, 40, 40));
    cv::putText(canvas, "no camera frame in the log", {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {200, 200, 200}, 1, cv::LINE_AA);
  } else {
    frame_.copyTo(canvas);
  }
  for (std::size_t k = 1; k < track_px_.size(); ++k) {
    cv::line(canvas, track_px_[k - 1], track_px_[k], cv::Scalar(0, 220, 255), 1, cv::LINE_AA);
  }
  if (!track_px_.empty()) {
    cv::circle(canvas, track_px_.front(), 5, cv::Scalar(0, 255, 0), 2, cv::LINE_AA);
    cv::circle(canvas, track_px_.back(), 5, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  }
  cv::putText(canvas, "feature track: start green, end red", {10, height - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              {0, 220, 255}, 1, cv::LINE_AA);
  const std::string path = dir + "/camera_view.png";
  figure.save(path);
  return path;
}

std::vector<std::string> RunPlots::write(const std::string& dir) const {
  std::vector<std::string> written;
  if (!angular_.t.empty()) {
    linePlot(dir + "/angular_error.png", "angle between the optical axis and the target", "error [deg]",
             {{&angular_, kColours[2]}});
    linePlot(dir + "/pixel_error.png", "pixel error", "error [px]", {{&pixel_, kColours[0]}});
    written.push_back(dir + "/angular_error.png");
    written.push_back(dir + "/pixel_error.png");
  }
  if (!setpoint_[0].t.empty()) {
    Lines lines;
    for (int i = 0; i < 3; ++i) {
      lines.push_back({&setpoint_[i], kColours[i] * 0.6});
      lines.push_back({&measured_[i], kColours[i]});
    }
    linePlot(dir + "/pressures.png", "sPAM pressures: set-point (dark) and measured (light), sPAM 1 blue, 2 green, 3 red",
             "pressure [kPa]", lines);
    written.push_back(dir + "/pressures.png");
  }
  if (anyData(beta_, 4) || !beta_truth_.t.empty()) {
    linePlot(dir + "/beta.png", "beta: Eq. 50 (blue), model-aided (green), bend-checked (purple), true (red)",
             "beta [rad]",
             {{&beta_[1], kColours[0]}, {&beta_[2], kColours[1]}, {&beta_[3], kPurple}, {&beta_truth_, kColours[2]}});
    written.push_back(dir + "/beta.png");
  }
  if (!tip_x_.t.empty()) {
    plot::Figure figure(1, 2, 560, 460);
    const plot::Range z = rangeOf({&tip_x_}, true);
    plot::Range lateral = rangeOf({&tip_x_, &tip_y_}, false);
    lateral.include(0.0);
    plot::Panel top = figure.panel(0, 0, "true tip path, top view", "base z [m]", "base x [m]", z, lateral, true);
    top.line(tip_x_.t, tip_x_.v, kColours[0], 2);
    plot::Panel side = figure.panel(0, 1, "true tip path, side view", "base z [m]", "base y [m]", z, lateral, true);
    side.line(tip_y_.t, tip_y_.v, kColours[1], 2);
    figure.save(dir + "/tip_path.png");
    written.push_back(dir + "/tip_path.png");
  }
  if (!track_px_.empty() || !frame_.empty()) written.push_back(writeCameraView(dir));
  return written;
}

std::vector<std::string> writeRunPlots(const std::vector<nodes::RecordedMessage>& messages, const std::string& dir,
                                       int camera_width_px, int camera_height_px) {
  RunPlots plots(camera_width_px, camera_height_px);
  for (const nodes::RecordedMessage& m : messages) plots.add(m.utime, m.channel, m.bytes.data(), m.bytes.size());
  return plots.write(dir);
}

}  // namespace vine::cli
