# vine::tracker_node: the tracker process's node logic: frames from a source (the bus's
# VINE_CAMERA, or a file or device through vine::visp), one of vine::visp's trackers, the
# feature out on VINE_FEATURE; and the serial tracker hardware as a feature source. The
# trackers, the file and V4L2 sources and the display are the ViSP adapter library's
# (visp_adapters/).
add_library(vine_tracker_node
  src/lcm_frame_source.cpp
  src/serial_feature_node.cpp
  src/tracker_node.cpp
)
add_library(vine::tracker_node ALIAS vine_tracker_node)
target_include_directories(vine_tracker_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_tracker_node PUBLIC vine::bus vine::nodes vine::visp PRIVATE vine_warnings)
