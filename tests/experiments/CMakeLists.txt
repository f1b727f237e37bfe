# vine_evaluate_tests: the scenario generator and the sweep library of `vine evaluate`
# (experiments/scenario_generator.hpp, evaluate.hpp, process_pool.hpp). Fast: no closed loop.
add_executable(vine_evaluate_tests scenario_generator_test.cpp scenario_family_test.cpp evaluate_test.cpp)
target_include_directories(vine_evaluate_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(vine_evaluate_tests PRIVATE vine::experiments vine::io vine_test_support GTest::gtest_main vine_warnings)
target_compile_definitions(vine_evaluate_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(vine_evaluate_tests DISCOVERY_TIMEOUT 60)
