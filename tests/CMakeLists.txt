include(GoogleTest)

# Test support: the six-equation reference solver and shared helpers.
add_library(vine_test_support support/six_equation_solver.cpp support/run_command.cpp)
target_include_directories(vine_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vine_test_support PUBLIC vine::vine Ceres::ceres GTest::gtest PRIVATE vine_warnings)

add_executable(vine_unit_tests
  kinematics_test.cpp
  jacobian_test.cpp
  robot_yaml_test.cpp
  csv_test.cpp
  calibration_test.cpp
)
target_link_libraries(vine_unit_tests PRIVATE vine_test_support vine::io GTest::gtest_main vine_warnings)
target_compile_definitions(vine_unit_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(vine_unit_tests DISCOVERY_TIMEOUT 60)

if(VINE_BUILD_APPS)
  # A test executable that runs the `vine` tool as a user would (VINE_CLI, VINE_SOURCE_DIR).
  function(vine_cli_test name)
    cmake_parse_arguments(ARG "SERIAL" "" "SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE vine_test_support ${ARG_LIBS} GTest::gtest_main vine_warnings)
    target_compile_definitions(${name} PRIVATE
      VINE_CLI="$<TARGET_FILE:vine_cli>" VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name} vine_cli)
    if(ARG_SERIAL)
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
    else()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
    endif()
  endfunction()

  vine_cli_test(vine_cli_tests SOURCES cli/cli_test.cpp LIBS vine::io nlohmann_json::nlohmann_json)
  vine_cli_test(vine_calibrate_cli_tests SOURCES cli/calibrate_cli_test.cpp LIBS vine::io nlohmann_json::nlohmann_json)
  vine_cli_test(vine_report_cli_tests SOURCES cli/report_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
  vine_cli_test(vine_imu_align_tests SOURCES cli/imu_align_test.cpp LIBS vine::app nlohmann_json::nlohmann_json)
  vine_cli_test(vine_hardware_check_tests SERIAL
    SOURCES cli/hardware_check_test.cpp support/fake_pneumatics.cpp support/fake_bno055.cpp support/pseudo_terminal.cpp
    LIBS vine::nodes)

  add_executable(vine_node_tests nodes/valve_controller_test.cpp nodes/imu_node_test.cpp
    support/fake_pneumatics.cpp support/fake_bno055.cpp support/pseudo_terminal.cpp)
  target_include_directories(vine_node_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(vine_node_tests PRIVATE vine::nodes GTest::gtest_main vine_warnings)
  gtest_discover_tests(vine_node_tests DISCOVERY_TIMEOUT 60)

  # Processes over udpm inside a private network namespace the test makes (needs root).
  add_test(NAME valves_process_udpm
    COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/system/valves_process_test.py
            ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(valves_process_udpm PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
  add_test(NAME demo_lockstep_grow_to_light
    COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/system/demo_lockstep_test.py
            ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(demo_lockstep_grow_to_light PROPERTIES TIMEOUT 600)
  add_test(NAME demo_processes_udpm
    COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/system/demo_processes_test.py
            ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(demo_processes_udpm PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  add_test(NAME launcher_restart_and_log
    COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/system/launcher_test.py
            ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(launcher_restart_and_log PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)

  add_executable(vine_tracker_tests nodes/tracker_node_test.cpp)
  target_link_libraries(vine_tracker_tests PRIVATE vine::tracker_node GTest::gtest_main vine_warnings)
  gtest_discover_tests(vine_tracker_tests DISCOVERY_TIMEOUT 60)

  add_executable(vine_lcm_types_tests lcm_types_test.cpp)
  target_link_libraries(vine_lcm_types_tests PRIVATE vine::lcmtypes GTest::gtest_main vine_warnings)
  gtest_discover_tests(vine_lcm_types_tests DISCOVERY_TIMEOUT 60)
endif()

# The installed package from a separate CMake project (find_package(vine), vine::vine).
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DGENERATOR=${CMAKE_GENERATOR} -DPREFIX_PATH=${CMAKE_PREFIX_PATH}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
add_subdirectory(sim)
add_subdirectory(servo)
