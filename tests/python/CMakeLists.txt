# Python side (python/vine_tools), run with the project's .venv as a user runs it.
set(vine_venv_python ${PROJECT_SOURCE_DIR}/.venv/bin/python)
add_test(NAME vine_tools_log
  COMMAND ${vine_venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/log_test.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(vine_tools_log PROPERTIES TIMEOUT 180)
if(VINE_LCM_JAR)
  add_test(NAME lcm_spy_finds_types
    COMMAND ${vine_venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/lcm_spy_types_test.py
            ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${VINE_LCM_JAR})
  set_tests_properties(lcm_spy_finds_types PROPERTIES TIMEOUT 120)
endif()
add_test(NAME vine_export_mcap
  COMMAND ${vine_venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/export_test.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(vine_export_mcap PROPERTIES TIMEOUT 300)
# The live bridge over udpm inside a private network namespace the test makes (needs root).
add_test(NAME foxglove_bridge_udpm
  COMMAND ${vine_venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/bridge_test.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(foxglove_bridge_udpm PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
# The installed tools from another folder (cmake --install into a scratch prefix).
add_test(NAME installed_tools_demo_lockstep
  COMMAND ${vine_venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/installed_tools_test.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(installed_tools_demo_lockstep PROPERTIES TIMEOUT 900)
# Figures: the C++ side's data files drawn by vine_tools.figures (one plotting path).
add_test(NAME vine_figures
  COMMAND ${vine_venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/figures_test.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(vine_figures PROPERTIES TIMEOUT 300)
