# vine::plot: PNG figures on OpenCV drawing (app layer).
add_library(vine_plot src/figure.cpp)
add_library(vine::plot ALIAS vine_plot)
target_include_directories(vine_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_plot PUBLIC vine::vine ${OpenCV_LIBS} PRIVATE vine::io vine_warnings)
target_include_directories(vine_plot SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
