// Every channel's decoder (bus/typed_channel.hpp's decodeChecked: LCM's decode behind the
// length checks, then the message checks) on the same bytes, as if they had arrived on a
// channel of each type. Seeds: one message per channel from the recorded logs (scripts/fuzz.sh
// splits data/logs with vine_fuzz_seeds).
#include "fuzz_target.hpp"
#include "vine/bus/typed_channel.hpp"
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
#include "vine_lcm/sim_truth_t.hpp"
#include "vine_lcm/valve_output_t.hpp"
#include "vine_lcm/waypoint_list_t.hpp"

namespace {

template <typename... Types>
void decodeAsEach(const std::uint8_t* data, std::size_t size) {
  vine::bus::ChannelCounters counters;
  (static_cast<void>(vine::bus::decodeChecked<Types>(data, size, counters)), ...);
  // Each decode either delivers or counts exactly one drop.
  if (counters.received + counters.dropped() != static_cast<std::int64_t>(sizeof...(Types))) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vine_lcm;
  decodeAsEach<camera_image_t, designation_t, emergency_vent_t, growth_command_t, growth_state_t,
               image_feature_t, imu_t, jacobian_calibration_t, manual_command_t, operator_command_t,
               pressure_command_t, pressure_state_t, process_health_t, sensor_pressures_t, servo_status_t,
               sim_truth_t, valve_output_t, waypoint_list_t>(data, size);
  return 0;
}
