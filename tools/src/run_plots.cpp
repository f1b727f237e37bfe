#include "vine/tools/run_plots.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "vine/angles.hpp"
#include "vine/demand.hpp"
#include "vine/io/csv.hpp"

#include "vine/plot/figure.hpp"
#include "vine/tools/report_figures.hpp"

namespace vine::tools {
namespace {

constexpr int kSpamColour[3] = {0, 1, 2};  // palette: sPAM 1 blue, 2 vermillion, 3 green (same in every figure)

bool anyData(const Series* series, int n) {
  for (int i = 0; i < n; ++i) {
    if (!series[i].t.empty()) return true;
  }
  return false;
}

std::string centimetres(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f cm", 100.0 * m);
  return buf;
}

}  // namespace

RunPlots::RunPlots(const KannalaBrandtCamera& camera)
    : camera_width_px_(static_cast<int>(camera.width)),
      camera_height_px_(static_cast<int>(camera.height)),
      desired_feature_px_(camera.u0, camera.v0) {}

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
  } else if (channel == ch::kSimBody) {
    if (auto b = bus::decodeChecked<vine_lcm::sim_body_t>(data, size, counters_)) addBody(t, *b);
  } else if (channel == ch::kFeature) {
    if (auto f = bus::decodeChecked<vine_lcm::image_feature_t>(data, size, counters_); f && f->valid) {
      track_px_.emplace_back(f->pixel_uv[0], f->pixel_uv[1]);
    }
  } else if (channel == ch::kCamera && frame_.empty()) {
    if (auto image = bus::decodeChecked<vine_lcm::camera_image_t>(data, size, counters_)) addFrame(*image);
  }
}

void RunPlots::addStatus(double t, const vine_lcm::servo_status_t& s) {
  // While calibrating the servo measures no error (it reports 0): a gap, and the period shaded.
  const bool calibrating = s.state == vine_lcm::servo_status_t::STATE_CALIBRATING;
  if (calibrating) {
    if (!last_calibrating_) calibrating_s_.push_back({t, t});
    calibrating_s_.back().second = t;
  }
  last_calibrating_ = calibrating;
  angular_.add(t, calibrating ? NAN : s.angular_error_deg);
  pixel_.add(t, calibrating ? NAN : s.pixel_error_px);
  if (s.beta_estimator >= 1 && s.beta_estimator <= 3) beta_[s.beta_estimator].add(t, s.beta_rad * kDegPerRad);
}

void RunPlots::addTruth(double t, const vine_lcm::sim_truth_t& s) {
  beta_truth_.add(t, s.beta_rad * kDegPerRad);  // degrees, as the report's spin figure
  if (s.target_index >= 0 && std::isfinite(s.target_distance_m)) {
    if (approaches_.empty() || approaches_.back().target_index != s.target_index) {
      approaches_.push_back({s.target_index, t, s.target_distance_m, false});
    } else if (s.target_distance_m < approaches_.back().distance_m) {
      approaches_.back() = {s.target_index, t, s.target_distance_m, false};
    } else if (s.target_distance_m > approaches_.back().distance_m + 1e-3) {
      approaches_.back().passed = true;  // 1 mm beyond its closest: the tip has passed the target
    }
  }
  tip_x_.add(s.tip_position_m[2], s.tip_position_m[0]);  // (base z, base x)
  tip_y_.add(s.tip_position_m[2], s.tip_position_m[1]);
}

void RunPlots::addBody(double t, const vine_lcm::sim_body_t& b) {
  if (bodies_.empty() || t >= bodies_.back().t_s + 1.0) bodies_.emplace_back();  // else the latest replaces it
  Body& body = bodies_.back();
  if (body.nodes_Base.empty()) body.t_s = t;
  body.nodes_Base.clear();
  body.contacts_Base.clear();
  for (int k = 0; k < b.node_count; ++k) body.nodes_Base.push_back({b.node_position_m[k][0], b.node_position_m[k][1], b.node_position_m[k][2]});
  for (int k = 0; k < b.contact_count; ++k) body.contacts_Base.push_back({b.contact_point_m[k][0], b.contact_point_m[k][1], b.contact_point_m[k][2]});
}

void RunPlots::drawScene(plot::Panel& panel, int lateral_axis, const std::vector<Eigen::Vector3d>& near_targets_Base) const {
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    std::vector<double> z, lateral;
    for (const auto& p : bodies_[k].nodes_Base) {
      z.push_back(p[2]);
      lateral.push_back(p[lateral_axis]);
    }
    const bool last = k + 1 == bodies_.size();
    const std::string label = last ? "body at the end" : (k == 0 ? "body, every second" : "");
    panel.line(z, lateral, {label, last ? 1 : plot::kGrey, false, last ? 2.0 : 0.6});
  }
  if (!near_targets_Base.empty()) {
    std::vector<double> z, lateral;
    for (const auto& q : near_targets_Base) z.push_back(q[2]), lateral.push_back(q[lateral_axis]);
    panel.points(z, lateral, "targets", 1, 9.0, "x");  // as in the report's closed-loop figures
  }
  if (bodies_.empty() || bodies_.back().contacts_Base.empty()) return;
  std::vector<double> z, lateral;
  for (const auto& p : bodies_.back().contacts_Base) {
    z.push_back(p[2]);
    lateral.push_back(p[lateral_axis]);
  }
  panel.points(z, lateral, "contact at the end", 5, 5.0, "x");
}

void RunPlots::addFrame(const vine_lcm::camera_image_t& image) {
  // Kept as it came (grey or BGR): camera_view_frame.png is the frame itself.
  frame_ = cv::Mat(image.height, image.width, image.channels == 1 ? CV_8UC1 : CV_8UC3,
                   const_cast<std::uint8_t*>(image.data.data()))
               .clone();
}

std::string RunPlots::writeCameraView(const std::string& dir) const {
  const int width = frame_.empty() ? camera_width_px_ : frame_.cols;
  const int height = frame_.empty() ? camera_height_px_ : frame_.rows;
  plot::Figure figure(1, 1, 720, 570);
  plot::Panel& panel = figure.panel(0, 0, frame_.empty() ? "Tip camera (no camera frame in the log)"
                                                         : "Tip camera, the log's first frame",
                                    "u [px]", "v [px]");
  panel.imageAxes(width, height);
  if (!frame_.empty()) {
    // The frame is the figure's data, written as a plain PNG beside its JSON (OpenCV encodes,
    // vine_tools.figures draws it under the track).
    std::vector<uchar> png;
    if (!cv::imencode(".png", frame_, png)) throw vine::InvalidInput(dir + "/camera_view_frame.png: PNG encoding failed");
    io::writeTextFileAtomically(dir + "/camera_view_frame.png", std::string(png.begin(), png.end()));
    panel.image("camera_view_frame.png", width, height);
  }
  if (!track_px_.empty()) {
    std::vector<double> u, v;
    for (const cv::Point2d& p : track_px_) u.push_back(p.x), v.push_back(p.y);
    panel.line(u, v, {"feature track (" + std::to_string(track_px_.size()) + " frames)", 4, false, 1.2});
    panel.points({u.front()}, {v.front()}, "start", 5, 8.0, "o");
    panel.points({u.back()}, {v.back()}, "end", 1, 8.0, "s");
  }
  panel.points({desired_feature_px_.x()}, {desired_feature_px_.y()}, "target s* (principal point)", 3, 14.0, "+");
  const std::string path = dir + "/camera_view.png";
  figure.save(path);
  return path;
}

void RunPlots::markRun(plot::Panel& panel, const std::string& calibration_label) const {
  for (std::size_t k = 0; k < calibrating_s_.size(); ++k) {
    panel.span(calibrating_s_[k].first, calibrating_s_[k].second, k ? "" : calibration_label);
  }
  for (const Approach& a : approaches_) {
    if (!a.passed) continue;
    panel.vline(a.t_s, "tip passed target " + std::to_string(a.target_index) + " (closest " + centimetres(a.distance_m) + ")",
                3);  // the report's colour for it (black is its step)
  }
}

std::string RunPlots::writeTipPath(const std::string& path, const std::string& title) const {
  if (tip_x_.t.empty()) return "";
  std::vector<Eigen::Vector3d> path_Base;
  for (std::size_t k = 0; k < tip_x_.t.size(); ++k) path_Base.emplace_back(tip_x_.v[k], tip_y_.v[k], tip_x_.t[k]);
  std::string far;
  const std::vector<Eigen::Vector3d> near = tools::targetsInView(path_Base, targets_Base_, far);
  plot::Figure figure(1, 2, 560, 460);
  figure.title(title + (far.empty() ? "" : "; beyond the view: " + far));
  plot::Panel& top = figure.panel(0, 0, "top view", "base z [m]", "base x [m]", {}, {}, true);
  drawScene(top, 0, near);
  top.line(tip_x_.t, tip_x_.v, {"tip", 0}).points({tip_x_.t.front()}, {tip_x_.v.front()}, "start", 7, 6.0);
  plot::Panel& side = figure.panel(0, 1, "side view", "base z [m]", "base y [m]", {}, {}, true);
  drawScene(side, 1, near);
  side.line(tip_y_.t, tip_y_.v, {"tip", 2}).points({tip_y_.t.front()}, {tip_y_.v.front()}, "start", 7, 6.0);
  figure.save(path);
  return path;
}

std::vector<std::string> RunPlots::write(const std::string& dir) const {
  plot::DrawingBatch batch;  // every figure of the run in one Python process
  std::vector<std::string> written;
  if (!angular_.t.empty()) {
    plot::Figure angular(1, 1, 900, 400);
    plot::Panel& a = angular.panel(0, 0, "Angle between the optical axis and the target", "time [s]", "angular error [deg]");
    markRun(a, "calibrating (no error measured)");
    a.line(angular_.t, angular_.v, {"servo (from the tracked feature)", 0});
    angular.save(dir + "/angular_error.png");
    plot::Figure pixel(1, 1, 900, 400);
    plot::Panel& p = pixel.panel(0, 0, "Feature error in the image", "time [s]", "pixel error [px]");
    markRun(p, "calibrating (no error measured)");
    p.line(pixel_.t, pixel_.v, {"|s* - s| in fisheye pixels", 0});
    pixel.save(dir + "/pixel_error.png");
    written.push_back(dir + "/angular_error.png");
    written.push_back(dir + "/pixel_error.png");
  }
  if (!setpoint_[0].t.empty()) {
    plot::Figure figure(1, 1, 900, 420);
    plot::Panel& panel = figure.panel(0, 0, "sPAM pressures", "time [s]", "pressure [kPa]");
    markRun(panel, "calibrating (Jacobian strokes)");
    for (int i = 0; i < 3; ++i) {
      const std::string spam = "sPAM " + std::to_string(i + 1);
      panel.line(setpoint_[i].t, setpoint_[i].v, {spam + " set-point", kSpamColour[i], true, 1.2});
      panel.line(measured_[i].t, measured_[i].v, {spam + " measured", kSpamColour[i], false, 1.5});
    }
    figure.save(dir + "/pressures.png");
    written.push_back(dir + "/pressures.png");
  }
  if (anyData(beta_, 4) || !beta_truth_.t.empty()) {
    plot::Figure figure(1, 1, 900, 420);
    plot::Panel& panel = figure.panel(0, 0, "Camera spin about the optical axis (beta)", "time [s]", "beta [deg]");
    markRun(panel, "calibrating (Jacobian strokes)");
    if (!beta_[1].t.empty()) panel.line(beta_[1].t, beta_[1].v, {"servo, Eq. 50", 0});
    if (!beta_[2].t.empty()) panel.line(beta_[2].t, beta_[2].v, {"servo, model-aided", 1});
    if (!beta_[3].t.empty()) panel.line(beta_[3].t, beta_[3].v, {"servo, bend-checked", 3});
    if (!beta_truth_.t.empty()) panel.line(beta_truth_.t, beta_truth_.v, {"true (simulator)", 7, true, 1.0});
    figure.save(dir + "/beta.png");
    written.push_back(dir + "/beta.png");
  }
  if (!tip_x_.t.empty()) written.push_back(writeTipPath(dir + "/tip_path.png"));
  if (!track_px_.empty() || !frame_.empty()) written.push_back(writeCameraView(dir));
  batch.draw();
  return written;
}

std::vector<std::string> writeRunPlots(const std::vector<nodes::RecordedMessage>& messages, const std::string& dir,
                                       const KannalaBrandtCamera& camera, std::vector<Eigen::Vector3d> targets_Base) {
  RunPlots plots(camera);
  plots.setTargets(std::move(targets_Base));
  for (const nodes::RecordedMessage& m : messages) plots.add(m.utime, m.channel, m.bytes.data(), m.bytes.size());
  return plots.write(dir);
}

}  // namespace vine::tools
