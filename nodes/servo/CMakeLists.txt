# vine::servo_node: servo::ServoController on the bus.
add_library(vine_servo_node src/servo_node.cpp)
add_library(vine::servo_node ALIAS vine_servo_node)
target_include_directories(vine_servo_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_servo_node PUBLIC vine::bus vine::vine PRIVATE vine_warnings)
