cmake_minimum_required(VERSION 3.22)
project(vine VERSION 0.1.0 LANGUAGES C CXX)

option(VINE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VINE_BUILD_BENCH "Build the Google Benchmark suite (build/bin/vine_bench)" ON)
option(VINE_BUILD_APPS "Build the command-line tools (needs yaml-cpp, CLI11, OpenCV, LCM)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)

# Warnings for our own targets only (third-party headers are included as SYSTEM).
add_library(vine_warnings INTERFACE)
target_compile_options(vine_warnings INTERFACE -Wall -Wextra -Wpedantic)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)

add_subdirectory(libvine)

if(VINE_BUILD_APPS)
  find_package(yaml-cpp REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
  find_package(lcm REQUIRED)
  include(${LCM_USE_FILE})
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(sodium REQUIRED IMPORTED_TARGET libsodium)  # the bus's message authentication
  pkg_check_modules(turbojpeg REQUIRED IMPORTED_TARGET libturbojpeg)  # the simulated camera's JPEG
  add_subdirectory(lcmtypes)
  add_subdirectory(io)
  find_package(VISP REQUIRED)
  add_subdirectory(sim)
  add_subdirectory(visp_adapters)
  add_subdirectory(bus)
  add_subdirectory(firmware/valve_board)
  add_subdirectory(nodes)
  add_subdirectory(experiments)
  add_subdirectory(runtime)
  add_subdirectory(launcher)
  add_subdirectory(plot)
  add_subdirectory(camera_calibration)
  add_subdirectory(tools)
  add_subdirectory(apps)
  add_subdirectory(fuzz)
endif()

if(VINE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(VINE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# ---- install: libvine with an exported package (find_package(vine) -> vine::vine) ----
include(CMakePackageConfigHelpers)
install(TARGETS vine EXPORT vineTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY libvine/include/vine DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT vineTargets NAMESPACE vine:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vine)
configure_package_config_file(cmake/vineConfig.cmake.in
  ${PROJECT_BINARY_DIR}/vineConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vine)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vineConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vineConfig.cmake ${PROJECT_BINARY_DIR}/vineConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vine)

# ---- install: the tools, their configs and the Python side ----
# PREFIX/bin: vine, vine-launch and the processes (they find each other side by side);
# PREFIX/share/vine/config: the configs the tools look for beside their install (io/data_path.hpp);
# PREFIX/lib/vine/python: vine_tools and the generated vine_lcm (plot/include/vine/plot/python_tools.hpp).
if(VINE_BUILD_APPS)
  set(vine_tools vine_cli vine_launch process_valves process_imu process_sim process_tracker process_servo)
  # LCM's shared library lives in the .venv (not on the loader's path): name its folder in the
  # installed tools' RPATH.
  get_target_property(vine_lcm_library lcm LOCATION)
  get_filename_component(vine_lcm_library_dir "${vine_lcm_library}" DIRECTORY)
  set_target_properties(${vine_tools} PROPERTIES INSTALL_RPATH "${vine_lcm_library_dir}")
  install(TARGETS ${vine_tools} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY config DESTINATION ${CMAKE_INSTALL_DATADIR}/vine)
  install(DIRECTORY python/vine_tools DESTINATION lib/vine/python PATTERN __pycache__ EXCLUDE)
  install(DIRECTORY ${VINE_LCM_PYTHON_DIR}/vine_lcm DESTINATION lib/vine/python PATTERN __pycache__ EXCLUDE)
endif()
