# LCM message types, compiled with lcm-gen into the header-only target vine::lcmtypes.
lcm_wrap_types(
  CPP_HEADERS vine_lcm_cpp_headers
  CPP11
  camera_image_t.lcm
  designation_t.lcm
  emergency_vent_t.lcm
  growth_command_t.lcm
  growth_state_t.lcm
  image_feature_t.lcm
  imu_t.lcm
  jacobian_calibration_t.lcm
  manual_command_t.lcm
  operator_command_t.lcm
  pressure_command_t.lcm
  pressure_state_t.lcm
  process_health_t.lcm
  sensor_pressures_t.lcm
  servo_status_t.lcm
  sim_truth_t.lcm
  valve_output_t.lcm
  waypoint_list_t.lcm
)
lcm_add_library(vine_lcmtypes CPP ${vine_lcm_cpp_headers})
add_library(vine::lcmtypes ALIAS vine_lcmtypes)
target_include_directories(vine_lcmtypes INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
