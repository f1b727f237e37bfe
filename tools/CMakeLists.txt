# vine::tools: the work of the `vine` commands as library functions that tests call (the
# report, the workspace sweep's files, the progress bar); apps/vine holds their options.
add_library(vine_tools src/report.cpp src/report_figures.cpp src/workspace_output.cpp src/progress_bar.cpp)
add_library(vine::tools ALIAS vine_tools)
target_include_directories(vine_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_tools PUBLIC vine::vine vine::experiments
                      PRIVATE vine::io vine::scenario_yaml vine::plot vine::system nlohmann_json::nlohmann_json vine_warnings)
