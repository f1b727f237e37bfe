# apps/: the mains and the `vine` tool's argument handling; the libraries they use are
# top-level folders (runtime/, launcher/, plot/, camera_calibration/, tools/).

# Process executables: target process_<name>, file processes/vine_<name>.cpp, binary vine-<name>.
foreach(name valves imu sim tracker servo)
  add_executable(process_${name} processes/vine_${name}.cpp)
  set_target_properties(process_${name} PROPERTIES OUTPUT_NAME vine-${name})
  target_link_libraries(process_${name} PRIVATE vine::app CLI11::CLI11 vine_warnings)
endforeach()
target_link_libraries(process_valves PRIVATE vine::process_config)
target_link_libraries(process_imu PRIVATE vine::process_config)
target_link_libraries(process_sim PRIVATE vine::sim_node vine::scenario_yaml)
target_link_libraries(process_tracker PRIVATE vine::tracker_node vine::visp)
target_link_libraries(process_servo PRIVATE vine::eye_in_hand vine::visp)

add_executable(vine_cli
  vine/camera_command.cpp
  vine/camera_check_command.cpp
  vine/main.cpp
  vine/cli_support.cpp
  vine/kinematics_command.cpp
  vine/calibrate_command.cpp
  vine/hardware_command.cpp
  vine/imu_command.cpp
  vine/demo_command.cpp
  vine/op_command.cpp
  vine/replay_command.cpp
  vine/plot_command.cpp
  vine/report_command.cpp
  vine/export_command.cpp
  vine/evaluate_command.cpp
)

set_target_properties(vine_cli PROPERTIES OUTPUT_NAME vine)
add_dependencies(vine_cli vine_lcm_python)
target_link_libraries(vine_cli PRIVATE vine::vine vine::io vine::process_config vine::plot vine::app vine_launcher vine::system vine::experiments vine::tools vine::camera_calibration CLI11::CLI11
                      nlohmann_json::nlohmann_json vine_warnings)

add_executable(vine_launch launcher/main.cpp)
set_target_properties(vine_launch PROPERTIES OUTPUT_NAME vine-launch)
target_link_libraries(vine_launch PRIVATE vine_launcher CLI11::CLI11 vine_warnings)
