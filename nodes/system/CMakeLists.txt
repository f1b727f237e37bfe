# vine::system: every node in one process over the in-memory bus (lockstep).
add_library(vine_system src/lockstep_system.cpp src/recorded_run.cpp src/servo_replay.cpp)
add_library(vine::system ALIAS vine_system)
target_include_directories(vine_system PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_system PUBLIC vine::sim_node vine::servo_node vine::tracker_node vine::nodes vine::visp vine::io vine::scenario_yaml PRIVATE vine_warnings)
