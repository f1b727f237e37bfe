#include "vine/nodes/eye_in_hand.hpp"

#include <cstdio>

namespace vine::nodes {
namespace {

std::string formatted(const char* format, double a, double b = 0.0, double c = 0.0) {
  char text[128];
  std::snprintf(text, sizeof text, format, a, b, c);
  return text;
}

Eigen::Vector2d direction(visp::OperatorKey key) {
  switch (key) {
    case visp::OperatorKey::kUp: return {0.0, -1.0};  // image up = -v
    case visp::OperatorKey::kDown: return {0.0, 1.0};
    case visp::OperatorKey::kLeft: return {-1.0, 0.0};
    case visp::OperatorKey::kRight: return {1.0, 0.0};
    default: return {0.0, 0.0};
  }
}

}  // namespace

bool stepWithOwnTracker(TrackerNode& tracker, ServoNode& servo, std::int64_t now_us) {
  const bool tracked = tracker.step(now_us);
  if (tracked) servo.feedFeature(tracker.lastFeature());
  servo.step(now_us);
  return tracked;
}

bool applyOperatorKey(visp::OperatorKey key, ServoNode& servo, std::int64_t now_us, const OperatorKeyOptions& options) {
  servo::ServoController& c = servo.controller();
  const bool manual = c.state() == servo::ServoState::kManual;
  switch (key) {
    case visp::OperatorKey::kNone: break;
    case visp::OperatorKey::kUp:
    case visp::OperatorKey::kDown:
    case visp::OperatorKey::kLeft:
    case visp::OperatorKey::kRight:
      if (manual) {
        servo.manual(true, options.manual_rate_per_s * direction(key), now_us);
      } else {
        c.setDesiredFeaturePx(c.desiredFeaturePx() + options.nudge_px * direction(key));
      }
      break;
    case visp::OperatorKey::kPause:
      servo.command(c.state() == servo::ServoState::kHolding ? servo::OperatorCommand::kResume
                                                            : servo::OperatorCommand::kHold);
      break;
    case visp::OperatorKey::kManual: servo.manual(!manual, Eigen::Vector2d::Zero(), now_us); break;
    case visp::OperatorKey::kRecalibrate: servo.command(servo::OperatorCommand::kRecalibrate); break;
    case visp::OperatorKey::kQuit: return false;
  }
  return true;
}

visp::DisplayOverlay servoOverlay(const ServoNode& servo, const vine_lcm::image_feature_t* feature) {
  const servo::ServoStatus& s = servo.output().status;
  visp::DisplayOverlay overlay;
  if (feature && feature->valid) {
    overlay.feature_uv_px = Eigen::Vector2d(feature->pixel_uv[0], feature->pixel_uv[1]);
    overlay.feature_valid = true;
  }
  overlay.target_uv_px = servo.controller().desiredFeaturePx();
  overlay.lines.push_back(std::string("state: ") + servo::servoStateName(s.state) +
                          (feature && !feature->valid ? " (tracker: target lost)" : ""));
  overlay.lines.push_back(formatted("error: %.2f deg, %.1f px", s.angular_error_deg, s.pixel_error_px));
  overlay.lines.push_back(formatted("set-point: %.2f %.2f %.2f kPa", s.setpoint_kpa[0], s.setpoint_kpa[1], s.setpoint_kpa[2]));
  const servo::PressureStateInput& p = servo.inputs().pressure;
  if (p.received) {
    overlay.lines.push_back(
        formatted("measured: %.2f %.2f %.2f kPa", p.measured_kpa[0], p.measured_kpa[1], p.measured_kpa[2]));
  }
  overlay.lines.push_back(formatted("beta: %.1f deg", s.beta.beta_rad * 57.29577951308232));
  return overlay;
}

}  // namespace vine::nodes
