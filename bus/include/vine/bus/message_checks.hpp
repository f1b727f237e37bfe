#pragma once
// Checks every decoded message must pass before anyone acts on it (DESIGN.md section 4):
// every float finite, every enum known, every variable-length array within its documented
// maximum. A message that fails is dropped and counted, never clamped: range handling
// (clamp and flag) is the receiver's business, because only it knows the limits.
#include <cstddef>
#include <cstdint>

#include "vine_lcm/camera_image_t.hpp"
#include "vine_lcm/designation_t.hpp"
#include "vine_lcm/emergency_vent_t.hpp"
#include "vine_lcm/growth_command_t.hpp"
#include "vine_lcm/growth_state_t.hpp"
#include "vine_lcm/image_feature_t.hpp"
#include "vine_lcm/imu_t.hpp"
#include "vine_lcm/jacobian_calibration_t.hpp"
#include "vine_lcm/manual_command_t.hpp"
#include "vine_lcm/operator_command_t.hpp"
#include "vine_lcm/pressure_command_t.hpp"
#include "vine_lcm/pressure_state_t.hpp"
#include "vine_lcm/process_health_t.hpp"
#include "vine_lcm/sensor_pressures_t.hpp"
#include "vine_lcm/servo_status_t.hpp"
#include "vine_lcm/sim_body_t.hpp"
#include "vine_lcm/spin_estimates_t.hpp"
#include "vine_lcm/sim_truth_t.hpp"
#include "vine_lcm/valve_output_t.hpp"
#include "vine_lcm/waypoint_list_t.hpp"

namespace vine::bus {

bool isWellFormed(const vine_lcm::pressure_command_t& m);
bool isWellFormed(const vine_lcm::valve_output_t& m);
bool isWellFormed(const vine_lcm::sensor_pressures_t& m);
bool isWellFormed(const vine_lcm::pressure_state_t& m);
bool isWellFormed(const vine_lcm::growth_command_t& m);
bool isWellFormed(const vine_lcm::growth_state_t& m);
bool isWellFormed(const vine_lcm::imu_t& m);
bool isWellFormed(const vine_lcm::image_feature_t& m);
bool isWellFormed(const vine_lcm::camera_image_t& m);
bool isWellFormed(const vine_lcm::designation_t& m);
bool isWellFormed(const vine_lcm::waypoint_list_t& m);
bool isWellFormed(const vine_lcm::emergency_vent_t& m);
bool isWellFormed(const vine_lcm::manual_command_t& m);
bool isWellFormed(const vine_lcm::operator_command_t& m);
bool isWellFormed(const vine_lcm::servo_status_t& m);
bool isWellFormed(const vine_lcm::jacobian_calibration_t& m);
bool isWellFormed(const vine_lcm::process_health_t& m);
bool isWellFormed(const vine_lcm::sim_truth_t& m);
bool isWellFormed(const vine_lcm::sim_body_t& m);
bool isWellFormed(const vine_lcm::spin_estimates_t& m);

/// Before decoding a type with a variable-length array or a string: is the declared length
/// within the documented maximum and the bytes present? (LCM's generated decode allocates
/// the declared length of an array before checking it, and takes a string's length minus
/// one without checking it is positive.) Fixed-size types always pass.
template <typename T>
bool declaredLengthsPlausible(const std::uint8_t*, std::size_t) {
  return true;
}
template <>
bool declaredLengthsPlausible<vine_lcm::camera_image_t>(const std::uint8_t* data, std::size_t size);
template <>
bool declaredLengthsPlausible<vine_lcm::waypoint_list_t>(const std::uint8_t* data, std::size_t size);
template <>
bool declaredLengthsPlausible<vine_lcm::jacobian_calibration_t>(const std::uint8_t* data, std::size_t size);
template <>
bool declaredLengthsPlausible<vine_lcm::servo_status_t>(const std::uint8_t* data, std::size_t size);
template <>
bool declaredLengthsPlausible<vine_lcm::process_health_t>(const std::uint8_t* data, std::size_t size);

}  // namespace vine::bus
