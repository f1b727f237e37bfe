add_subdirectory(plot)

# vine::app: process loop, signals, process configs (shared by every process main).
add_library(vine_app common/src/process_loop.cpp common/src/node_configs.cpp common/src/private_netns.cpp
  common/src/process_bus.cpp common/src/systemd_notify.cpp)
add_library(vine::app ALIAS vine_app)
target_include_directories(vine_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common/include)
target_link_libraries(vine_app PUBLIC vine::nodes vine::io PRIVATE vine_warnings)

# Process executables: target process_<name>, file processes/vine_<name>.cpp, binary vine-<name>.
foreach(name valves imu sim tracker servo)
  add_executable(process_${name} processes/vine_${name}.cpp)
  set_target_properties(process_${name} PROPERTIES OUTPUT_NAME vine-${name})
  target_link_libraries(process_${name} PRIVATE vine::app CLI11::CLI11 vine_warnings)
endforeach()
target_link_libraries(process_sim PRIVATE vine::sim_node vine::scenario_yaml)
target_link_libraries(process_tracker PRIVATE vine::tracker_node vine::visp)
target_link_libraries(process_servo PRIVATE vine::eye_in_hand vine::visp)

# vine::camera_calibration: fisheye intrinsics from chessboard views (OpenCV cv::fisheye).
add_library(vine_camera_calibration camera_calibration/src/fisheye_calibration.cpp)
add_library(vine::camera_calibration ALIAS vine_camera_calibration)
target_include_directories(vine_camera_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/camera_calibration/include)
target_include_directories(vine_camera_calibration SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vine_camera_calibration PUBLIC vine::vine vine::visp opencv_core PRIVATE opencv_calib3d opencv_imgproc vine_warnings)

add_executable(vine_cli
  vine/camera_command.cpp
  vine/camera_check_command.cpp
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
  vine/demo_monitor.cpp
  vine/op_command.cpp
  vine/run_plots.cpp
  vine/replay_command.cpp
  vine/plot_command.cpp
  vine/report_command.cpp
  vine/report_figures.cpp
  vine/export_command.cpp
  vine/evaluate_command.cpp
  vine/evaluate_plots.cpp
)
add_dependencies(vine_cli vine_lcm_field_visitors)
set_target_properties(vine_cli PROPERTIES OUTPUT_NAME vine)
add_dependencies(vine_cli vine_lcm_python)
target_link_libraries(vine_cli PRIVATE vine::vine vine::io vine::plot vine::app vine_launcher vine::system vine::experiments vine::camera_calibration visp_sensor visp_gui opencv_videoio
                      opencv_imgcodecs opencv_imgproc CLI11::CLI11
                      nlohmann_json::nlohmann_json vine_warnings)

# The launcher as a library (vine-launch, and `vine demo` which runs the processes itself).
add_library(vine_launcher launcher/launcher.cpp launcher/real_time_watch.cpp)
target_include_directories(vine_launcher PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/launcher)
target_link_libraries(vine_launcher PUBLIC vine::app PRIVATE vine_warnings)

add_executable(vine_launch launcher/main.cpp)
set_target_properties(vine_launch PROPERTIES OUTPUT_NAME vine-launch)
target_link_libraries(vine_launch PRIVATE vine_launcher CLI11::CLI11 vine_warnings)
