# vine::visp: the ViSP/OpenCV adapter library, above libvine and the configuration layer:
#   the camera model through ViSP: its conversion (camera.cpp), its files (YAML, ViSP XML:
#     camera_file.cpp) and the fisheye projection the simulator renders with (fisheye_camera.cpp);
#   the trackers on camera frames: vpDot2 for a light or blob, KLT and SSD template tracking
#     for a designated object (blob_tracker, feature_tracker, patch_trackers), and the colour
#     key that gives those a marker's colour (colour_key);
#   frames from files and devices: video files and image sequences (vpVideoReader) and V4L2
#     cameras (frame_source, v4l2_camera); the bus's own source is the tracker node's;
#   the X11 display the processes share (camera_display);
#   ViSP's interaction matrix, twist transforms and vpQuadProg, beside libvine's Eigen
#     implementations (tests/servo cross-checks them).
add_library(vine_visp
  src/blob_tracker.cpp
  src/colour_key.cpp
  src/camera.cpp
  src/camera_display.cpp
  src/camera_file.cpp
  src/eigen_conversions.cpp
  src/feature_tracker.cpp
  src/fisheye_camera.cpp
  src/frame_source.cpp
  src/image_jacobian_visp.cpp
  src/patch_trackers.cpp
  src/quadprog_box.cpp
  src/v4l2_camera.cpp
)
add_library(vine::visp ALIAS vine_visp)
target_include_directories(vine_visp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vine_visp SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
target_link_libraries(vine_visp PUBLIC vine::vine vine::io visp_core visp_visual_features visp_blob visp_klt visp_tt
                      visp_io visp_gui opencv_core opencv_imgproc opencv_imgcodecs
                      PRIVATE vine_warnings)
