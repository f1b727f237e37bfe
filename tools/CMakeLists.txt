# vine::tools: the work of the `vine` commands as library functions that tests call (the
# report, calibrate, the workspace sweep's files, a run's plots, the evaluation's plots, the
# hardware check, the progress bar); apps/vine holds their options.
add_library(vine_tools
  src/calibrate.cpp
  src/calibrate_figures.cpp
  src/evaluate_plots.cpp
  src/hardware_check.cpp
  src/json_support.cpp
  src/progress_bar.cpp
  src/report.cpp
  src/report_figures.cpp
  src/run_plots.cpp
  src/workspace_output.cpp
)
add_library(vine::tools ALIAS vine_tools)
target_include_directories(vine_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vine_tools SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vine_tools PUBLIC vine::vine vine::experiments vine::system vine::plot vine::app
                      nlohmann_json::nlohmann_json
                      PRIVATE vine::io vine::scenario_yaml opencv_imgcodecs opencv_imgproc opencv_videoio vine_warnings)
