add_executable(vine_bench kinematics_bench.cpp)
target_link_libraries(vine_bench PRIVATE vine::vine vine_test_support benchmark::benchmark vine_warnings)
