# vine_sim_tests: the simulator. Kept fast (well under 90 s on the shared CI cores).
if(NOT TARGET vine_sim)
  return()
endif()
add_executable(vine_sim_tests
  allocation_test.cpp
  backbone_test.cpp
  bode_test.cpp
  camera_effects_test.cpp
  contact_test.cpp
  imu_test.cpp
  pneumatics_test.cpp
  render_test.cpp
  scenario_yaml_test.cpp
  simulator_test.cpp
  step_metrics_test.cpp
)
target_link_libraries(vine_sim_tests PRIVATE vine::sim vine::scenario_yaml vine::experiments vine::io vine_test_support GTest::gtest_main vine_warnings)
target_compile_definitions(vine_sim_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(vine_sim_tests DISCOVERY_TIMEOUT 60)
