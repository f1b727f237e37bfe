# vine::tracker_node: ViSP trackers on camera frames (vpDot2 for a light or blob, KLT and SSD
# template tracking for a designated object), frame sources (LCM, V4L2, video, images) and
# the ViSP display the processes share.
add_library(vine_tracker_node
  src/blob_tracker.cpp
  src/feature_tracker.cpp
  src/patch_trackers.cpp
  src/frame_source.cpp
  src/v4l2_camera.cpp
  src/serial_feature_node.cpp
  src/tracker_node.cpp
  src/camera_display.cpp
)
add_library(vine::tracker_node ALIAS vine_tracker_node)
target_include_directories(vine_tracker_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vine_tracker_node SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
target_link_libraries(vine_tracker_node PUBLIC vine::bus vine::nodes ${VISP_LIBRARIES} ${OpenCV_LIBS} PRIVATE vine_warnings)
