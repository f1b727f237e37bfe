# vine::nodes: one class per process, built from options + a bus (+ a backend), stepped by
# step(now_us). No globals, no clocks inside.
add_library(vine_nodes
  src/bno055.cpp
  src/imu_node.cpp
  src/serial_line.cpp
  src/serial_valve_backend.cpp
  src/sim_valve_backend.cpp
  src/valve_controller.cpp
)
add_library(vine::nodes ALIAS vine_nodes)
target_include_directories(vine_nodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_nodes PUBLIC vine::bus vine::vine vine::valve_board PRIVATE vine_warnings)
add_subdirectory(tracker)
add_subdirectory(servo)
add_subdirectory(sim)
add_subdirectory(system)
