# vine::servo_node: servo::ServoController on the bus.
add_library(vine_servo_node src/servo_node.cpp)
add_library(vine::servo_node ALIAS vine_servo_node)
target_include_directories(vine_servo_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_servo_node PUBLIC vine::bus vine::vine PRIVATE vine::io vine_warnings)

# vine::eye_in_hand: the servo with its own camera and tracker, keys and display overlay.
add_library(vine_eye_in_hand src/eye_in_hand.cpp)
add_library(vine::eye_in_hand ALIAS vine_eye_in_hand)
target_link_libraries(vine_eye_in_hand PUBLIC vine::servo_node vine::tracker_node PRIVATE vine_warnings)
