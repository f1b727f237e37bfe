# vine::app: what every process main shares: the fixed-rate loop, stop signals, the bus a
# process opens (key, authentication), private network namespaces, systemd notification,
# runProcessMain (parse, run, exit statuses).
add_library(vine_app src/process_loop.cpp src/private_netns.cpp
  src/process_bus.cpp src/systemd_notify.cpp)
add_library(vine::app ALIAS vine_app)
target_include_directories(vine_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_app PUBLIC vine::nodes vine::io CLI11::CLI11 PRIVATE vine_warnings)
