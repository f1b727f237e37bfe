# LCM message types, compiled with lcm-gen into the header-only target vine::lcmtypes.
lcm_wrap_types(
  CPP_HEADERS vine_lcm_cpp_headers
  CPP11
  pressure_command_t.lcm
)
lcm_add_library(vine_lcmtypes CPP ${vine_lcm_cpp_headers})
add_library(vine::lcmtypes ALIAS vine_lcmtypes)
target_include_directories(vine_lcmtypes INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
