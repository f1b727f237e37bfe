# vine::io: files in and out (robot YAML, numeric CSV, exact number text). Above libvine.
add_library(vine_io
  src/csv.cpp
  src/numbers.cpp
  src/robot_yaml.cpp
  src/strict_yaml.cpp
)
add_library(vine::io ALIAS vine_io)
target_include_directories(vine_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_io PUBLIC vine::vine yaml-cpp PRIVATE vine_warnings)
