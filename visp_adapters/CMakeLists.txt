# vine::visp: the ViSP adapters: the camera model's conversion and files (YAML, ViSP XML),
# interaction matrix, twist transforms and vpQuadProg,
# beside libvine's Eigen implementations (tests/servo cross-checks them). Above libvine.
add_library(vine_visp
  src/camera.cpp
  src/camera_file.cpp
  src/eigen_conversions.cpp
  src/fisheye_camera.cpp
  src/image_jacobian_visp.cpp
  src/quadprog_box.cpp
)
add_library(vine::visp ALIAS vine_visp)
target_include_directories(vine_visp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(vine_visp SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
target_link_libraries(vine_visp PUBLIC vine::vine vine::io visp_core visp_visual_features
                      PRIVATE vine_warnings)
