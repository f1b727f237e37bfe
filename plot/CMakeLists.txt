# vine::plot: figures as data (JSON beside each figure) drawn by one matplotlib module,
# python/vine_tools/figures.py, run with the .venv's interpreter (python_tools.hpp).
add_library(vine_plot src/figure.cpp src/python_tools.cpp)
add_library(vine::plot ALIAS vine_plot)
target_include_directories(vine_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_plot PUBLIC vine::vine ${OpenCV_LIBS} PRIVATE vine::io nlohmann_json::nlohmann_json vine_warnings)
target_include_directories(vine_plot SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The Python side: the .venv's interpreter and where vine_tools and vine_lcm are (build tree).
target_compile_definitions(vine_plot PRIVATE VINE_PYTHON_INTERPRETER="${PROJECT_SOURCE_DIR}/.venv/bin/python"
  VINE_PYTHON_SOURCE_DIR="${PROJECT_SOURCE_DIR}/python" VINE_LCM_PYTHON_DIR="${VINE_LCM_PYTHON_DIR}")
