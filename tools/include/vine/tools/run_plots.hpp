#pragma once
// Plots of a run from its messages (a lockstep run's record or an LCM log): one code path for
// `vine demo` and `vine plot`. Messages are added one at a time (add), then write() draws:
//   angular_error.png, pixel_error.png  servo_status_t errors against time, the calibration
//                     period shaded (no error is measured then), the instants where the tip
//                     passed each target marked (closest approach in sim_truth_t)
//   pressures.png     sPAM set-points and measured pressures (pressure_state_t)
//   beta.png          the servo's beta per estimator, and the true beta (sim_truth_t)
//   tip_path.png      the true tip path, two projections (sim_truth_t), the targets when known
//                     (setTargets: `vine demo` has the scenario, a log has not), the body's shape
//                     (sim_body_t) every second of the run and at its end, and the points
//                     where the tube touches the scene at the end
//   camera_view.png   the log's first camera frame (else image axes of the camera's size) with
//                     the feature track (image_feature_t pixels), its start and end, and the
//                     servo's target s* (the principal point, servo.yaml's default)
// Each figure's data is written beside it (NAME.json; the camera frame as
// camera_view_frame.png) and drawn by vine_tools.figures into NAME.png and NAME.pdf
// (plot/include/vine/plot/figure.hpp).
// A plot whose data is absent is not written.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "vine/bus/typed_channel.hpp"
#include "vine/kannala_brandt_camera.hpp"
#include "vine/plot/figure.hpp"
#include "vine/nodes/lockstep_system.hpp"

namespace vine::tools {

struct Series {
  std::vector<double> t, v;
  void add(double time, double value) {
    t.push_back(time);
    v.push_back(value);
  }
};

class RunPlots {
 public:
  /// The camera gives the camera view's size without a frame and the target s* (its principal point).
  explicit RunPlots(const KannalaBrandtCamera& camera);
  /// One message; a message that fails decoding or checking is counted and skipped.
  void add(std::int64_t utime, const std::string& channel, const std::uint8_t* data, std::size_t size);
  /// Whether add() needs this channel's data (camera frames: only until one is kept).
  bool wants(const std::string& channel) const;
  /// The scenario's target positions (p_BaseTarget_Base), drawn in tip_path.png.
  void setTargets(std::vector<Eigen::Vector3d> targets_Base) { targets_Base_ = std::move(targets_Base); }
  /// Writes the plots into `dir` (which must exist); returns the files written.
  std::vector<std::string> write(const std::string& dir) const;
  /// The true tip path and body (top and side views) alone, at `path` (PNG); "" without truth.
  std::string writeTipPath(const std::string& path, const std::string& title = "True tip path (simulator)") const;
  std::int64_t dropped() const { return counters_.dropped(); }

 private:
  void addStatus(double t, const vine_lcm::servo_status_t& s);
  void addTruth(double t, const vine_lcm::sim_truth_t& s);
  void addBody(double t, const vine_lcm::sim_body_t& b);
  // Bodies, targets near the path and contacts; lateral_axis 0: base x, 1: base y.
  void drawScene(plot::Panel& panel, int lateral_axis, const std::vector<Eigen::Vector3d>& near_targets_Base) const;
  void addFrame(const vine_lcm::camera_image_t& image);
  std::string writeCameraView(const std::string& dir) const;
  void markRun(plot::Panel& panel, const std::string& calibration_label) const;  // calibration shaded, targets passed marked

  bool have_t0_ = false;
  double t0_s_ = 0.0;
  bus::ChannelCounters counters_;
  Series angular_, pixel_, setpoint_[3], measured_[3], beta_truth_, beta_[4];  // by servo_status_t.beta_estimator
  std::vector<std::pair<double, double>> calibrating_s_;
  bool last_calibrating_ = false;  // [start, end] of each calibration period
  struct Approach {
    int target_index;
    double t_s, distance_m;
    bool passed;  // the distance grew again afterwards
  };
  std::vector<Approach> approaches_;  // closest approach to each target in turn (sim_truth_t)
  Series tip_x_, tip_y_;  // against base z
  struct Body {
    double t_s;
    std::vector<std::array<double, 3>> nodes_Base, contacts_Base;
  };
  std::vector<Eigen::Vector3d> targets_Base_;
  std::vector<Body> bodies_;  // one a second (the last replaced until the next second), p_Base
  std::vector<cv::Point2d> track_px_;
  cv::Mat frame_;
  int camera_width_px_, camera_height_px_;
  Eigen::Vector2d desired_feature_px_;  // s*, fisheye pixels
};

/// Every message of a lockstep record through RunPlots (with the scenario's targets).
std::vector<std::string> writeRunPlots(const std::vector<nodes::RecordedMessage>& messages, const std::string& dir,
                                       const KannalaBrandtCamera& camera, std::vector<Eigen::Vector3d> targets_Base = {});

}  // namespace vine::tools
