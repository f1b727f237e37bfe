# vine::sim: the simulator of the robot, its valves, tip camera and IMU, as a
# lockstep library: no clock, no LCM, no files. On libvine, Eigen and ViSP's camera model
# (vine::visp converts the one camera model, vine::KannalaBrandtCamera).
add_library(vine_sim
  src/camera_pose_history.cpp
  src/chessboard_view.cpp
  src/contact.cpp
  src/discrete_backbone.cpp
  src/jpeg_round_trip.cpp
  src/pneumatics.cpp
  src/renderer.cpp
  src/scenario.cpp
  src/scenario_operator.cpp
  src/simulator.cpp
)
add_library(vine::sim ALIAS vine_sim)
target_include_directories(vine_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vine_sim SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
target_link_libraries(vine_sim PUBLIC vine::vine vine::visp visp_core PRIVATE vine_warnings)
# The camera's JPEG (MJPG) artefacts: libjpeg-turbo's TurboJPEG (an encoder, not an image library).
target_link_libraries(vine_sim PRIVATE PkgConfig::turbojpeg)

# vine::scenario_yaml: the scenario and physics files (config/scenarios, config/robots/*_physics)
# into vine::sim's structs; beside the simulator, on the configuration layer (vine::io) and the
# camera file (vine::visp).
add_library(vine_scenario_yaml src/scenario_yaml.cpp)
add_library(vine::scenario_yaml ALIAS vine_scenario_yaml)
target_link_libraries(vine_scenario_yaml PUBLIC vine::sim vine::io vine::visp PRIVATE vine_warnings)

# Renders a scenario's tip-camera frames to PNG (the pictures in docs/simulator.md).
add_executable(vine_sim_frames tools/sim_frames.cpp)
target_link_libraries(vine_sim_frames PRIVATE vine::sim vine::scenario_yaml ${OpenCV_LIBS} vine_warnings)
target_include_directories(vine_sim_frames SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The renderer's per-pixel loops vectorise only when sqrt sets no errno and floor may be
# assumed not to trap (neither changes a result: Vine never reads errno or FP exceptions).
set_source_files_properties(src/renderer.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
