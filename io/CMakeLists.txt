# vine::io: files in and out (robot YAML, numeric CSV, exact number text). Above libvine.
add_library(vine_io
  src/csv.cpp
  src/numbers.cpp
  src/robot_yaml.cpp
  src/jacobian_calibration_file.cpp
  src/servo_yaml.cpp
  src/strict_yaml.cpp
  src/camera_yaml.cpp
  src/scenario_yaml.cpp
)
add_library(vine::io ALIAS vine_io)
target_include_directories(vine_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_io PUBLIC vine::vine yaml-cpp PRIVATE vine_warnings)
# Camera and simulator-scenario files (camera_yaml, scenario_yaml) fill vine::sim's structs.
target_link_libraries(vine_io PUBLIC vine_sim)
