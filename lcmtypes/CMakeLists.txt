# LCM message types, compiled with lcm-gen: C++ into the header-only target vine::lcmtypes,
# Python into build/lcmtypes/python/vine_lcm (the package python/vine_tools reads logs with
# them), Java into the jar build/lcmtypes/vine_lcmtypes.jar when a JDK is present (lcm-spy
# and lcm-logplayer-gui find the types on their CLASSPATH: README, "Looking at the data").
set(vine_lcm_files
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
  sim_body_t.lcm
  sim_truth_t.lcm
  spin_estimates_t.lcm
  valve_output_t.lcm
  waypoint_list_t.lcm
)
lcm_wrap_types(CPP_HEADERS vine_lcm_cpp_headers CPP11 ${vine_lcm_files})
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

# Python types (one package, vine_lcm, with an __init__.py that imports every type).
set(VINE_LCM_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR}/python CACHE INTERNAL "vine_lcm Python package's parent")
lcm_wrap_types(PYTHON_SOURCES vine_lcm_python_sources DESTINATION ${VINE_LCM_PYTHON_DIR} ${vine_lcm_files})
add_custom_target(vine_lcm_python ALL DEPENDS ${vine_lcm_python_sources})

# Java types and their jar, against LCM's own lcm.jar (the lcm-java target of find_package(lcm)).
find_package(Java 1.8 COMPONENTS Development)
if(Java_FOUND AND TARGET lcm-java)
  include(UseJava)
  lcm_wrap_types(JAVA_SOURCES vine_lcm_java_sources DESTINATION ${CMAKE_CURRENT_BINARY_DIR}/java ${vine_lcm_files})
  get_target_property(vine_lcm_java_lcm_jar lcm-java JAR_FILE)
  add_jar(vine_lcmtypes_jar SOURCES ${vine_lcm_java_sources} INCLUDE_JARS ${vine_lcm_java_lcm_jar}
          OUTPUT_NAME vine_lcmtypes)
  set(VINE_LCM_JAR ${CMAKE_CURRENT_BINARY_DIR}/vine_lcmtypes.jar CACHE INTERNAL "jar of the Java LCM types")
  set(VINE_LCM_CORE_JAR ${vine_lcm_java_lcm_jar} CACHE INTERNAL "LCM's lcm.jar")
  install_jar(vine_lcmtypes_jar DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
else()
  message(STATUS "No JDK (or no lcm.jar): the Java LCM types and their jar for lcm-spy are not built")
  set(VINE_LCM_JAR "" CACHE INTERNAL "jar of the Java LCM types")
endif()
