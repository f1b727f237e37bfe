include(GoogleTest)

# Test support: the six-equation reference solver and shared helpers.
add_library(vine_test_support support/six_equation_solver.cpp support/run_command.cpp)
target_include_directories(vine_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vine_test_support PUBLIC vine::vine Ceres::ceres GTest::gtest PRIVATE vine_warnings)

add_executable(vine_unit_tests
  kinematics_test.cpp
  jacobian_test.cpp
  robot_yaml_test.cpp
  csv_test.cpp
  calibration_test.cpp
)
target_link_libraries(vine_unit_tests PRIVATE vine_test_support vine::io GTest::gtest_main vine_warnings)
target_compile_definitions(vine_unit_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(vine_unit_tests DISCOVERY_TIMEOUT 60)

if(VINE_BUILD_APPS)
  # A GoogleTest executable with the tests' own includes and VINE_SOURCE_DIR; PROCESSES: the
  # process binaries it starts (built first; VINE_BIN_DIR is their folder); NO_DISCOVER: the
  # caller adds the ctest entries (e.g. under xvfb-run).
  function(vine_test name)
    cmake_parse_arguments(ARG "SERIAL;NO_DISCOVER" "" "SOURCES;LIBS;PROCESSES;PROPERTIES" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main vine_warnings)
    if(ARG_PROCESSES)
      list(GET ARG_PROCESSES 0 first_process)
      target_compile_definitions(${name} PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                 VINE_BIN_DIR="$<TARGET_FILE_DIR:${first_process}>")
      add_dependencies(${name} ${ARG_PROCESSES})
    else()
      target_compile_definitions(${name} PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    endif()
    if(ARG_SERIAL)
      list(APPEND ARG_PROPERTIES RUN_SERIAL TRUE)
    endif()
    if(ARG_NO_DISCOVER)
      return()
    elseif(ARG_PROPERTIES)
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${ARG_PROPERTIES})
    else()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
    endif()
  endfunction()

  # A test executable that runs the `vine` tool as a user would (VINE_CLI, VINE_SOURCE_DIR).
  function(vine_cli_test name)
    cmake_parse_arguments(ARG "SERIAL" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE vine_test_support ${ARG_LIBS} GTest::gtest_main vine_warnings)
    target_compile_definitions(${name} PRIVATE
      VINE_CLI="$<TARGET_FILE:vine_cli>" VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name} vine_cli)
    if(ARG_SERIAL)
      list(APPEND ARG_PROPERTIES RUN_SERIAL TRUE)
    endif()
    if(ARG_PROPERTIES)
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${ARG_PROPERTIES})
    else()
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
    endif()
  endfunction()

  vine_cli_test(vine_cli_tests SOURCES cli/cli_test.cpp LIBS vine::io nlohmann_json::nlohmann_json)
  vine_cli_test(vine_calibrate_cli_tests SOURCES cli/calibrate_cli_test.cpp LIBS vine::io nlohmann_json::nlohmann_json)
  vine_cli_test(vine_demo_cli_tests SOURCES cli/demo_cli_test.cpp)
  vine_cli_test(vine_replay_cli_tests SOURCES cli/replay_cli_test.cpp LIBS vine::bus nlohmann_json::nlohmann_json)
  vine_cli_test(vine_report_cli_tests SOURCES cli/report_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
  vine_cli_test(vine_evaluate_cli_tests SOURCES cli/evaluate_cli_test.cpp LIBS vine::io vine::scenario_yaml nlohmann_json::nlohmann_json)
  vine_cli_test(vine_imu_align_tests SOURCES cli/imu_align_test.cpp LIBS vine::app vine::process_config nlohmann_json::nlohmann_json)
  # The chessboard views the camera calibration tests share, rendered once per ctest run
  # (the tests render them themselves when run outside ctest).
  set(camera_views ${CMAKE_CURRENT_BINARY_DIR}/camera_views)
  add_test(NAME camera_views_synthesize
    COMMAND vine_cli camera synthesize --camera ${PROJECT_SOURCE_DIR}/config/cameras/tip_fisheye_170.yaml
            --board 9x6 --square-m 0.03 --views 20 --seed 3 --out ${camera_views})
  set_tests_properties(camera_views_synthesize PROPERTIES FIXTURES_SETUP camera_views)
  vine_cli_test(vine_camera_calibrate_tests SOURCES cli/camera_calibrate_test.cpp
    LIBS vine::io vine::visp vine::sim opencv_imgcodecs opencv_imgproc opencv_videoio nlohmann_json::nlohmann_json
    PROPERTIES FIXTURES_REQUIRED camera_views)
  target_include_directories(vine_camera_calibrate_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(vine_camera_calibrate_tests PRIVATE VINE_CAMERA_VIEWS="${camera_views}")

  add_executable(vine_camera_tests camera/fisheye_calibration_test.cpp camera/chessboard_views_test.cpp
    camera/camera_commands_test.cpp)
  target_link_libraries(vine_camera_tests PRIVATE vine::camera_calibration vine::sim vine::io opencv_calib3d GTest::gtest_main vine_warnings)
  target_compile_definitions(vine_camera_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(vine_camera_tests DISCOVERY_TIMEOUT 60)

  vine_cli_test(vine_hardware_check_tests SERIAL
    SOURCES cli/hardware_check_test.cpp support/fake_pneumatics.cpp support/fake_bno055.cpp support/pseudo_terminal.cpp
    LIBS vine::nodes vine::tools vine::process_config)

  vine_test(vine_node_tests SOURCES nodes/valve_controller_test.cpp nodes/authenticated_valves_test.cpp nodes/imu_node_test.cpp
    nodes/malformed_messages_test.cpp nodes/servo_node_test.cpp nodes/sim_node_test.cpp nodes/recovery_test.cpp nodes/node_rigs.cpp
    support/fake_pneumatics.cpp support/fake_bno055.cpp support/pseudo_terminal.cpp
    LIBS vine::system vine_servo_test_support)

  # The valve board's link: codec, budget, firmware logic, line rate, a stalled reader
  # (real time and vine-valves processes on pseudo-terminals: RUN_SERIAL).
  vine_test(vine_serial_link_tests SERIAL SOURCES nodes/serial_link_test.cpp support/fake_pneumatics.cpp
    support/pseudo_terminal.cpp LIBS vine::nodes vine_test_support PROCESSES process_valves)

  # The V4L2 source and `vine camera check` (vivid where the kernel has it), frame sizes.
  vine_cli_test(vine_camera_device_tests SOURCES cli/camera_check_test.cpp
    LIBS vine::tracker_node opencv_videoio)
  target_include_directories(vine_camera_device_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  add_dependencies(vine_camera_device_tests process_tracker)

  # The serial tracker source (tracker hardware on RS-232) on a pseudo-terminal.
  vine_test(vine_serial_tracker_tests SERIAL SOURCES nodes/serial_feature_test.cpp support/pseudo_terminal.cpp
    LIBS vine::tracker_node vine::visp vine::io vine_test_support PROCESSES process_tracker)

  # The configuration layer: descriptions, structured errors, process configs (io/).
  vine_test(vine_config_tests SOURCES io/config_files_test.cpp support/run_command.cpp
    LIBS vine::process_config vine::io)

  # The robot's launch file and configs load and validate with the processes' own loaders.
  add_executable(vine_robot_config_tests system/robot_launch_config_test.cpp)
  target_link_libraries(vine_robot_config_tests PRIVATE vine_launcher vine::app vine::io vine::process_config vine::visp vine::tracker_node
                        GTest::gtest_main vine_warnings)
  target_compile_definitions(vine_robot_config_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(vine_robot_config_tests DISCOVERY_TIMEOUT 60)

  # The same firmware cross-built for the AVR board where Debian's gcc-avr is installed.
  find_program(AVR_GCC avr-gcc)
  if(AVR_GCC)
    add_test(NAME valve_board_firmware_avr
      COMMAND sh -c "cmake -S '${PROJECT_SOURCE_DIR}/firmware/valve_board' -B '${CMAKE_CURRENT_BINARY_DIR}/firmware-avr' \
        -DCMAKE_TOOLCHAIN_FILE='${PROJECT_SOURCE_DIR}/firmware/valve_board/avr-toolchain.cmake' >/dev/null \
        && cmake --build '${CMAKE_CURRENT_BINARY_DIR}/firmware-avr' --clean-first")
    set_tests_properties(valve_board_firmware_avr PROPERTIES PASS_REGULAR_EXPRESSION "Program: +[0-9]+ bytes")
  endif()

  # A system test in Python: .venv's python tests/system/SCRIPT BUILD_DIR SOURCE_DIR [ARGS...].
  function(vine_python_test name script)
    cmake_parse_arguments(ARG "" "" "ARGS;PROPERTIES" ${ARGN})
    add_test(NAME ${name}
      COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/system/${script}
              ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${ARG_ARGS})
    set_tests_properties(${name} PROPERTIES ${ARG_PROPERTIES})
  endfunction()

  # Processes over udpm inside a private network namespace the test makes (needs root).
  vine_python_test(valves_process_udpm valves_process_test.py PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
  vine_python_test(demo_lockstep_grow_to_light demo_lockstep_test.py PROPERTIES TIMEOUT 600)
  vine_python_test(demo_processes_udpm demo_processes_test.py PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  # The servo killed 3 s after calibration: restarted, it resumes its persisted calibration and
  # the light is reached (6 of 6 runs, 2 of them with the other core busy:
  # at 11.2-14.6 s; with an earlier servo, 0 of 3, closest 0.072 m).
  vine_python_test(demo_processes_servo_killed demo_processes_test.py ARGS --kill vine-servo
    PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  vine_python_test(tracker_servo_processes_udpm tracker_servo_process_test.py PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)

  vine_python_test(operator_commands_udpm operator_test.py PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
  vine_python_test(bus_security_udpm security_test.py PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
  vine_python_test(launcher_restart_and_log launcher_test.py PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
  add_subdirectory(python)  # vine_tools (Python), lcm-spy, MCAP export, Foxglove bridge

  add_executable(vine_process_loop_tests nodes/process_loop_test.cpp)
  target_link_libraries(vine_process_loop_tests PRIVATE vine::app GTest::gtest_main vine_warnings)
  gtest_discover_tests(vine_process_loop_tests DISCOVERY_TIMEOUT 60)

  add_executable(vine_servo_operator_tests nodes/servo_operator_test.cpp)
  target_link_libraries(vine_servo_operator_tests PRIVATE vine::servo_node vine::io vine::visp GTest::gtest_main vine_warnings)
  target_compile_definitions(vine_servo_operator_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(vine_servo_operator_tests DISCOVERY_TIMEOUT 60)

  # Trackers, frame sources and the tracker node, on simulator-rendered frames.
  vine_test(vine_tracker_tests SOURCES nodes/tracker_node_test.cpp nodes/feature_tracker_test.cpp
    nodes/frame_source_test.cpp LIBS vine::tracker_node vine::sim vine::scenario_yaml vine::io vine_test_support)

  # The paper's closed-loop scenarios on the lockstep system: one ctest entry per scenario
  # (run them in parallel: ctest -j).
  add_executable(vine_lockstep_scenario_tests system/lockstep_scenarios_test.cpp)
  target_link_libraries(vine_lockstep_scenario_tests PRIVATE vine::system vine::io GTest::gtest_main vine_warnings)
  target_compile_definitions(vine_lockstep_scenario_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Fig. 20 takes 75-120 s of one core alone; beside a sweep and another test (4 jobs on 2
  # cores) it ran past 300 s. Simulated time, so a slow machine changes only the wall time.
  gtest_discover_tests(vine_lockstep_scenario_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

  # The eye-in-hand servo with its own tracker on simulator-rendered video; the vine-servo and
  # vine-tracker processes on file sources (memq://).
  vine_test(vine_eye_in_hand_tests SOURCES nodes/eye_in_hand_test.cpp
    LIBS vine::eye_in_hand vine::sim vine::scenario_yaml vine::io vine::visp vine_test_support PROCESSES process_servo process_tracker)

  # The ViSP display under a virtual X server (xvfb-run, Debian's xvfb package).
  vine_test(vine_display_tests NO_DISCOVER SOURCES nodes/display_test.cpp
    LIBS vine::tracker_node vine::sim vine::scenario_yaml vine::io vine_test_support PROCESSES process_tracker)
  find_program(XVFB_RUN xvfb-run)
  if(XVFB_RUN)
    add_test(NAME display_under_xvfb COMMAND ${XVFB_RUN} -a $<TARGET_FILE:vine_display_tests>)
    set_tests_properties(display_under_xvfb PROPERTIES TIMEOUT 60)
  endif()

  add_executable(vine_bus_tests bus/lcm_log_test.cpp bus/lossy_bus_test.cpp bus/authentication_test.cpp bus/subscription_test.cpp bus/servo_states_test.cpp
                 support/run_command.cpp)
  target_include_directories(vine_bus_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(vine_bus_tests PRIVATE vine::bus GTest::gtest_main vine_warnings)
  gtest_discover_tests(vine_bus_tests DISCOVERY_TIMEOUT 60)

  add_executable(vine_lockstep_tests system/lost_target_lockstep_test.cpp)
  target_link_libraries(vine_lockstep_tests PRIVATE vine::system vine::io GTest::gtest_main vine_warnings)
  target_compile_definitions(vine_lockstep_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(vine_lockstep_tests DISCOVERY_TIMEOUT 60)

  # The start-up calibration against the simulator's true Jacobian, growth hold and retry.
  add_executable(vine_calibration_lockstep_tests system/calibration_lockstep_test.cpp)
  target_link_libraries(vine_calibration_lockstep_tests PRIVATE vine::system vine::io GTest::gtest_main vine_warnings)
  target_compile_definitions(vine_calibration_lockstep_tests PRIVATE VINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(vine_calibration_lockstep_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

  # The safety processes link neither ViSP, nor OpenCV, nor the simulator: checked on
  # the libraries CMake gives their linker (cmake/VineLinkClosure.cmake), which --as-needed
  # would hide from ldd.
  include(${PROJECT_SOURCE_DIR}/cmake/VineLinkClosure.cmake)
  vine_write_link_closures(${PROJECT_BINARY_DIR}/link_closures.txt
    process_valves process_imu process_sim process_tracker process_servo vine_launch vine_cli)
  add_test(NAME process_links_valves_imu
    COMMAND ${CMAKE_COMMAND} -DCLOSURES=${PROJECT_BINARY_DIR}/link_closures.txt
            -DTARGETS=process_valves,process_imu -P ${CMAKE_CURRENT_SOURCE_DIR}/check_process_links.cmake)

  # Figures drawn together in one Python process (plot::DrawingBatch).
  vine_test(vine_plot_tests SOURCES plot/drawing_batch_test.cpp LIBS vine::plot)

  # The work of the `vine` commands as library functions (tools/).
  vine_test(vine_tools_tests SOURCES tools/report_test.cpp tools/calibrate_test.cpp tools/plots_test.cpp
    tools/commands_test.cpp
    LIBS vine::tools vine::io vine::process_config vine_test_support)

  add_executable(vine_lcm_types_tests lcm_types_test.cpp)
  target_link_libraries(vine_lcm_types_tests PRIVATE vine::lcmtypes GTest::gtest_main vine_warnings)
  gtest_discover_tests(vine_lcm_types_tests DISCOVERY_TIMEOUT 60)
endif()

# The installed package from a separate CMake project (find_package(vine), vine::vine).
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DGENERATOR=${CMAKE_GENERATOR} -DPREFIX_PATH=${CMAKE_PREFIX_PATH}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)
add_subdirectory(sim)
add_subdirectory(servo)
if(TARGET vine_fuzz_seeds)
  add_subdirectory(fuzz)
endif()
if(TARGET vine_experiments)
  add_subdirectory(experiments)
endif()
if(TARGET vine_tracker_node)
  add_subdirectory(real_images)  # the trackers on ViSP's real image sequences
endif()
