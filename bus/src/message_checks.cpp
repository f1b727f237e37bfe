#include "vine/bus/message_checks.hpp"

#include <cmath>
#include <cstring>

namespace vine::bus {
namespace {

template <std::size_t N>
bool allFinite(const double (&values)[N]) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

bool allFinite(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Big-endian int32 at `offset` after LCM's 8-byte fingerprint.
bool readInt32(const std::uint8_t* data, std::size_t size, std::size_t offset, std::int32_t& out) {
  offset += 8;
  if (size < offset + 4) return false;
  out = static_cast<std::int32_t>((std::uint32_t(data[offset]) << 24) | (std::uint32_t(data[offset + 1]) << 16) |
                                  (std::uint32_t(data[offset + 2]) << 8) | std::uint32_t(data[offset + 3]));
  return true;
}

// An LCM string at `offset` (after the fingerprint): int32 length, counting the terminating
// NUL, then the bytes. Plausible if 1 <= length <= the bytes left; `next` is where the
// field after it starts. (LCM's generated decode checks only length <= bytes left, then
// computes length - 1: a length of 0 or below is a std::length_error, INT32_MIN undefined
// behaviour; the fuzzer found it, fuzz/corpus/bus_messages/.)
bool plausibleString(const std::uint8_t* data, std::size_t size, std::size_t offset, std::size_t& next) {
  std::int32_t length = 0;
  if (!readInt32(data, size, offset, length) || length < 1) return false;
  next = offset + 4 + static_cast<std::size_t>(length);
  return next + 8 <= size;
}

}  // namespace

bool isWellFormed(const vine_lcm::pressure_command_t& m) {
  return allFinite(m.spam_pressure_kpa) && std::isfinite(m.main_tube_pressure_kpa);
}
bool isWellFormed(const vine_lcm::valve_output_t& m) {
  return allFinite(m.spam_valve) && std::isfinite(m.main_tube_valve);
}
bool isWellFormed(const vine_lcm::sensor_pressures_t& m) {
  return allFinite(m.spam_pressure_kpa) && std::isfinite(m.main_tube_pressure_kpa);
}
bool isWellFormed(const vine_lcm::pressure_state_t& m) {
  return allFinite(m.measured_spam_pressure_kpa) && allFinite(m.setpoint_spam_pressure_kpa) &&
         allFinite({m.measured_main_tube_pressure_kpa, m.setpoint_main_tube_pressure_kpa}) &&
         m.watchdog >= 0 && m.watchdog <= 3;
}
bool isWellFormed(const vine_lcm::growth_command_t& m) {
  return std::isfinite(m.rate_per_s) && m.kind >= vine_lcm::growth_command_t::KIND_RATE &&
         m.kind <= vine_lcm::growth_command_t::KIND_RELEASE;
}
bool isWellFormed(const vine_lcm::growth_state_t& m) {
  return allFinite({m.alpha, m.rate_per_s}) && m.alpha > 0.0;
}
bool isWellFormed(const vine_lcm::imu_t& m) {
  auto calib_ok = [](std::int8_t c) { return c >= 0 && c <= 3; };
  return allFinite(m.gravity_camera_mps2) && allFinite(m.orientation_wxyz) &&
         calib_ok(m.calibration_system) && calib_ok(m.calibration_gyro) &&
         calib_ok(m.calibration_accel) && calib_ok(m.calibration_mag);
}
bool isWellFormed(const vine_lcm::image_feature_t& m) {
  return allFinite(m.normalised_xy) && allFinite(m.pixel_uv) && std::isfinite(m.quality);
}
bool isWellFormed(const vine_lcm::camera_image_t& m) {
  return (m.channels == 1 || m.channels == 3) && m.width > 0 && m.height > 0 &&
         m.data_size <= vine_lcm::camera_image_t::MAX_DATA_SIZE &&
         static_cast<std::int64_t>(m.width) * m.height * m.channels == m.data_size;
}
bool isWellFormed(const vine_lcm::designation_t& m) {
  return allFinite(m.pixel_uv) && (m.kind == vine_lcm::designation_t::KIND_PIXEL ||
                                   m.kind == vine_lcm::designation_t::KIND_OBJECT);
}
bool isWellFormed(const vine_lcm::waypoint_list_t& m) {
  if (m.count < 0 || m.count > vine_lcm::waypoint_list_t::MAX_COUNT) return false;
  for (const vine_lcm::designation_t& d : m.waypoints) {
    if (!isWellFormed(d)) return false;
  }
  return true;
}
bool isWellFormed(const vine_lcm::emergency_vent_t&) { return true; }
bool isWellFormed(const vine_lcm::manual_command_t& m) { return allFinite(m.heading_rate_xy); }
bool isWellFormed(const vine_lcm::operator_command_t& m) {
  return m.command >= vine_lcm::operator_command_t::COMMAND_HOLD &&
         m.command <= vine_lcm::operator_command_t::COMMAND_RECALIBRATE;
}
bool isWellFormed(const vine_lcm::servo_status_t& m) {
  for (const auto& row : m.image_jacobian) {
    if (!allFinite(row)) return false;
  }
  return allFinite(m.feature_velocity_xy) && allFinite(m.commanded_spam_pressure_kpa) &&
         allFinite({m.angular_error_deg, m.pixel_error_px, m.beta_rad, m.kp_per_s, m.kd}) &&
         m.state >= vine_lcm::servo_status_t::STATE_IDLE &&
         m.state <= vine_lcm::servo_status_t::STATE_SEARCHING &&  // the last state (a search)
         m.operator_command >= vine_lcm::servo_status_t::OPERATOR_NONE &&
         m.operator_command <= vine_lcm::servo_status_t::OPERATOR_RECALIBRATE &&
         m.designations_received >= 0 && m.waypoint_lists_received >= 0;
}
bool isWellFormed(const vine_lcm::jacobian_calibration_t& m) {
  for (const auto& row : m.image_jacobian) {
    if (!allFinite(row)) return false;
  }
  return allFinite(m.spam_pressure_kpa) && allFinite(m.s0) &&
         allFinite({m.alpha, m.feature_noise, m.delta_kpa}) && m.strokes_per_spam >= 0;
}
bool isWellFormed(const vine_lcm::process_health_t& m) {
  return allFinite({m.uptime_s, m.nominal_rate_hz, m.step_rate_hz, m.lateness_mean_us, m.lateness_p99_us,
                    m.lateness_max_us});
}
bool isWellFormed(const vine_lcm::sim_truth_t& m) {
  return allFinite(m.tip_position_m) && allFinite(m.spam_pressure_kpa) &&
         allFinite({m.alpha, m.beta_rad, m.target_off_axis_deg, m.target_distance_m});
}

bool isWellFormed(const vine_lcm::spin_estimates_t& m) {
  return allFinite(m.beta_rad) && allFinite({m.bend_scale, m.droop_coefficient_rad, m.elevation_residual_rad}) && m.in_use >= 0 &&
         m.in_use <= 3;  // servo_status_t.beta_estimator's values
}

bool isWellFormed(const vine_lcm::sim_body_t& m) {
  if (m.node_count < 0 || m.node_count > vine_lcm::sim_body_t::MAX_NODES || m.contact_count < 0 ||
      m.contact_count > vine_lcm::sim_body_t::MAX_CONTACTS || m.contacts_omitted < 0) {
    return false;
  }
  for (int k = 0; k < m.node_count; ++k) {
    if (!allFinite(m.node_position_m[k])) return false;
  }
  for (int k = 0; k < m.contact_count; ++k) {
    if (!allFinite(m.contact_point_m[k]) || !allFinite(m.contact_normal_force_n[k]) ||
        !allFinite(m.contact_friction_force_n[k]) || !std::isfinite(m.contact_arc_length_m[k])) {
      return false;
    }
  }
  return allFinite({m.alpha, m.max_penetration_m});
}

template <>
bool declaredLengthsPlausible<vine_lcm::camera_image_t>(const std::uint8_t* data, std::size_t size) {
  std::int32_t data_size = 0;  // after utime, sequence (8 + 8), width, height (4 + 4), channels (1)
  return readInt32(data, size, 25, data_size) && data_size >= 0 &&
         data_size <= vine_lcm::camera_image_t::MAX_DATA_SIZE &&
         static_cast<std::size_t>(data_size) <= size;
}

template <>
bool declaredLengthsPlausible<vine_lcm::waypoint_list_t>(const std::uint8_t* data, std::size_t size) {
  std::int32_t count = 0;  // after utime, sequence (8 + 8)
  return readInt32(data, size, 16, count) && count >= 0 &&
         count <= vine_lcm::waypoint_list_t::MAX_COUNT;
}

template <>
bool declaredLengthsPlausible<vine_lcm::jacobian_calibration_t>(const std::uint8_t* data, std::size_t size) {
  std::size_t next = 0;  // status after utime, ok (8 + 1)
  return plausibleString(data, size, 9, next);
}

template <>
bool declaredLengthsPlausible<vine_lcm::servo_status_t>(const std::uint8_t* data, std::size_t size) {
  // calibration_status after the 205 bytes of fixed-size fields (servo_status_t.lcm's order)
  constexpr std::size_t kCalibrationStatusOffset = 205;
  std::size_t next = 0;
  return plausibleString(data, size, kCalibrationStatusOffset, next);
}

template <>
bool declaredLengthsPlausible<vine_lcm::process_health_t>(const std::uint8_t* data, std::size_t size) {
  std::size_t after_process = 0, after_status = 0;  // process after utime (8); status after pid and two counts
  return plausibleString(data, size, 8, after_process) &&
         plausibleString(data, size, after_process + 4 + 8 + 8, after_status);
}

}  // namespace vine::bus
