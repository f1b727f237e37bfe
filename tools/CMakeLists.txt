# vine::tools: the work of the `vine` commands as library functions that tests call: demo,
# replay, plot, export, evaluate (and its plots), report, calibrate, the operator's commands,
# kinematics fk/curvature and the workspace sweep's files, imu align, camera check, the
# hardware check, and what they share (a run's plots, the log-defect policy, the progress bar,
# JSON of Eigen values). apps/vine holds their options only.
add_library(vine_tools
  src/calibrate.cpp
  src/calibrate_figures.cpp
  src/camera_check.cpp
  src/command_outcome.cpp
  src/demo.cpp
  src/demo_monitor.cpp
  src/evaluate.cpp
  src/evaluate_plots.cpp
  src/export_mcap.cpp
  src/hardware_check.cpp
  src/imu_align.cpp
  src/json_support.cpp
  src/kinematics_commands.cpp
  src/operator_commands.cpp
  src/plot_log.cpp
  src/progress_bar.cpp
  src/replay.cpp
  src/report.cpp
  src/report_figures.cpp
  src/run_plots.cpp
  src/workspace_output.cpp
)
add_library(vine::tools ALIAS vine_tools)
target_include_directories(vine_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vine_tools SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vine_tools PUBLIC vine::vine vine::visp vine::experiments vine::system vine::plot vine::app
                      vine_launcher nlohmann_json::nlohmann_json  # vine_launcher: demo_monitor.hpp's RealTimeWatch
                      PRIVATE vine::io vine::process_config vine::scenario_yaml opencv_imgcodecs opencv_imgproc opencv_videoio vine_warnings)
add_dependencies(vine_tools vine_lcm_field_visitors)  # plot_log.cpp
