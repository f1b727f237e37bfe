# libvine: the model (Eigen and Ceres only; no LCM, no ViSP, no clocks, no files).
add_library(vine
  src/calibration.cpp
  src/calibration/gauges.cpp
  src/calibration/identifiability.cpp
  src/calibration/initialisation.cpp
  src/calibration/parameters.cpp
  src/calibration/result.cpp
  src/calibration/synthetic_data.cpp
  src/curvature_fit.cpp
  src/demand.cpp
  src/kannala_brandt_camera.cpp
  src/kinematics.cpp
  src/number_text.cpp
  src/random.cpp
  src/robot_parameters.cpp
  src/rotation_alignment.cpp
  src/settling_time.cpp
  src/workspace.cpp
  src/servo/bounded_least_squares.cpp
  src/servo/damped_error.cpp
  src/servo/gains.cpp
  src/servo/loop_margin.cpp
  src/servo/image_jacobian.cpp
  src/servo/online_jacobian.cpp
  src/servo/jacobian_calibration.cpp
  src/servo/servo_controller.cpp
  src/servo/servo_law.cpp
  src/servo/spin_estimator.cpp
  src/servo/waypoints.cpp
)
add_library(vine::vine ALIAS vine)
target_include_directories(vine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vine PUBLIC Eigen3::Eigen PRIVATE Ceres::ceres $<BUILD_INTERFACE:vine_warnings>)
target_compile_features(vine PUBLIC cxx_std_17)
