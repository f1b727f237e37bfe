# vine::sim_node: the simulator on the bus.
add_library(vine_sim_node src/sim_node.cpp)
add_library(vine::sim_node ALIAS vine_sim_node)
target_include_directories(vine_sim_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_sim_node PUBLIC vine::bus vine::nodes vine::sim PRIVATE vine_warnings)
