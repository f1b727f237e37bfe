# The launcher as a library (vine-launch, and `vine demo` which runs the processes itself).
add_library(vine_launcher src/launcher.cpp src/real_time_watch.cpp)
add_library(vine::launcher ALIAS vine_launcher)
target_include_directories(vine_launcher PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_launcher PUBLIC vine::app nlohmann_json::nlohmann_json PRIVATE vine_warnings)
