add_subdirectory(plot)

# vine::app: process loop, signals, process configs (shared by every process main).
add_library(vine_app common/src/process_loop.cpp common/src/node_configs.cpp)
add_library(vine::app ALIAS vine_app)
target_include_directories(vine_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common/include)
target_link_libraries(vine_app PUBLIC vine::nodes vine::io PRIVATE vine_warnings)

# Process executables: target process_<name>, file processes/vine_<name>.cpp, binary vine-<name>.
foreach(name valves imu sim tracker servo)
  add_executable(process_${name} processes/vine_${name}.cpp)
  set_target_properties(process_${name} PROPERTIES OUTPUT_NAME vine-${name})
  target_link_libraries(process_${name} PRIVATE vine::app CLI11::CLI11 vine_warnings)
endforeach()
target_link_libraries(process_sim PRIVATE vine::sim_node)
target_link_libraries(process_tracker PRIVATE vine::tracker_node vine::visp)
target_link_libraries(process_servo PRIVATE vine::servo_node)

add_executable(vine_cli
  vine/main.cpp
  vine/cli_support.cpp
  vine/kinematics_command.cpp
  vine/calibrate_command.cpp
  vine/calibrate_report.cpp
  vine/workspace_output.cpp
  vine/hardware_check.cpp
  vine/hardware_command.cpp
  vine/imu_command.cpp
  vine/demo_command.cpp
  vine/run_plots.cpp
  vine/report_command.cpp
  vine/report_figures.cpp
)
set_target_properties(vine_cli PROPERTIES OUTPUT_NAME vine)
target_link_libraries(vine_cli PRIVATE vine::vine vine::io vine::plot vine::app vine::system vine::experiments opencv_videoio CLI11::CLI11
                      nlohmann_json::nlohmann_json vine_warnings)

add_executable(vine_launch launcher/main.cpp launcher/launcher.cpp)
set_target_properties(vine_launch PROPERTIES OUTPUT_NAME vine-launch)
target_link_libraries(vine_launch PRIVATE vine::app CLI11::CLI11 vine_warnings)
