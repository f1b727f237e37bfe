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

# Field visitors for every type (CSV export of any channel: `vine plot LOG --csv CHANNEL`).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
file(GLOB vine_lcm_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(vine_lcm_field_visitors ${CMAKE_CURRENT_BINARY_DIR}/vine_lcm/field_visitors.hpp)
add_custom_command(
  OUTPUT ${vine_lcm_field_visitors}
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_field_visitors.py ${vine_lcm_field_visitors} ${vine_lcm_sources}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/gen_field_visitors.py ${vine_lcm_sources}
  COMMENT "Generating vine_lcm/field_visitors.hpp")
add_custom_target(vine_lcm_field_visitors DEPENDS ${vine_lcm_field_visitors})
