# vine::camera_calibration: fisheye intrinsics from chessboard views (OpenCV cv::fisheye), and
# the synthetic views' board poses and noise (`vine camera synthesize`).
add_library(vine_camera_calibration src/fisheye_calibration.cpp src/chessboard_views.cpp)
add_library(vine::camera_calibration ALIAS vine_camera_calibration)
target_include_directories(vine_camera_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vine_camera_calibration SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The calibration needs only the camera model (vine::vine) and its ViSP form; the synthetic
# views draw from the simulator's random stream and its chessboard.
target_link_libraries(vine_camera_calibration PUBLIC vine::vine vine::visp opencv_core
                      PRIVATE vine::sim opencv_calib3d opencv_imgproc vine_warnings)
