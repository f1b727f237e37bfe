# vine::camera_calibration: fisheye intrinsics from chessboard views (OpenCV cv::fisheye), the
# synthetic views' board poses and noise, and the work of `vine camera calibrate | synthesize`
# (camera_commands: frames from a folder or video, the calibration's files, rendered views).
add_library(vine_camera_calibration src/fisheye_calibration.cpp src/chessboard_views.cpp src/camera_commands.cpp
            src/camera_capture.cpp)
add_library(vine::camera_calibration ALIAS vine_camera_calibration)
target_include_directories(vine_camera_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vine_camera_calibration SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The calibration needs only the camera model (vine::vine) and its ViSP form; the synthetic
# views draw from the simulator's random stream and its chessboard.
target_link_libraries(vine_camera_calibration PUBLIC vine::vine vine::visp opencv_core nlohmann_json::nlohmann_json
                      PRIVATE vine::sim vine::io visp_sensor visp_gui opencv_calib3d opencv_imgproc opencv_imgcodecs opencv_videoio vine_warnings)
