# vine_real_image_tests: every tracker on ViSP's real image sequences (Debian's
# visp-images-data, installed by scripts/setup.sh) against references that use OpenCV only
# (docs/tracker_and_servo.md, "Real images"). A missing data folder fails the tests.
set(VINE_VISP_IMAGES_DIR /usr/share/visp-images-data/ViSP-images CACHE PATH
    "ViSP's image data (Debian's visp-images-data) for the real-image tracker tests")
add_executable(vine_real_image_tests real_image_tracker_test.cpp real_image_references.cpp)
target_include_directories(vine_real_image_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
target_include_directories(vine_real_image_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(vine_real_image_tests PRIVATE vine::tracker_node vine::visp vine::bus
  opencv_features2d opencv_calib3d opencv_videoio opencv_imgproc GTest::gtest_main vine_warnings)
target_compile_definitions(vine_real_image_tests PRIVATE VINE_VISP_IMAGES_DIR="${VINE_VISP_IMAGES_DIR}")
gtest_discover_tests(vine_real_image_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX real_images.
  PROPERTIES LABELS real_images TIMEOUT 120)
