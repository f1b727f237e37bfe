# vine::io: the configuration layer: strict YAML and the loaders of libvine's structs (robot,
# servo, Jacobian calibration), numeric CSV, exact number text. On libvine and yaml-cpp only.
add_library(vine_io
  src/closest_name.cpp
  src/csv.cpp
  src/data_path.cpp
  src/numbers.cpp
  src/robot_yaml.cpp
  src/jacobian_calibration_file.cpp
  src/servo_yaml.cpp
  src/strict_yaml.cpp
  src/yaml_archive.cpp
)
add_library(vine::io ALIAS vine_io)
target_include_directories(vine_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_io PUBLIC vine::vine yaml-cpp PRIVATE vine_warnings)
# Data files of a tool in build/bin are found in this source tree (data_path.hpp).
target_compile_definitions(vine_io PRIVATE VINE_IO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# vine::process_config: the configs of the processes (valves, IMU) into the nodes' option
# structs; on vine::io and vine::nodes only, so the safety processes link no ViSP, OpenCV or
# simulator (tests/check_process_links.cmake).
add_library(vine_process_config src/process_configs.cpp)
add_library(vine::process_config ALIAS vine_process_config)
target_link_libraries(vine_process_config PUBLIC vine::io vine::nodes PRIVATE vine_warnings)
