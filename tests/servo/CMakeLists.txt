# The servo's tests: vine_servo_tests. The ViSP cross-checks and the file tests
# need the apps layer (vine::visp, vine::io).
add_library(vine_servo_test_support STATIC servo_plant.cpp)
target_include_directories(vine_servo_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vine_servo_test_support PUBLIC vine::vine vine_test_support
                      PRIVATE vine_warnings)

add_executable(vine_servo_tests
  allocation_counter.cpp
  bvls_test.cpp
  calibration_test.cpp
  closed_loop_test.cpp
  controller_test.cpp
  damped_error_test.cpp
  loop_margin_test.cpp
  search_test.cpp
  image_jacobian_test.cpp
  online_jacobian_test.cpp
  spin_test.cpp
  waypoint_test.cpp
  kinematics_allocation_test.cpp
)
target_link_libraries(vine_servo_tests PRIVATE vine_servo_test_support GTest::gtest_main
                      vine_warnings)
if(TARGET vine::visp)
  target_sources(vine_servo_tests PRIVATE visp_crosscheck_test.cpp)
  target_link_libraries(vine_servo_tests PRIVATE vine::visp)
endif()
if(TARGET vine::io)
  target_sources(vine_servo_tests PRIVATE servo_io_test.cpp)
  target_link_libraries(vine_servo_tests PRIVATE vine::io)
  target_compile_definitions(vine_servo_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
gtest_discover_tests(vine_servo_tests DISCOVERY_TIMEOUT 60)
