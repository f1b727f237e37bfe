# vine::bus: LCM behind a small interface (LcmBus, InMemoryBus), typed channels, message checks,
# authenticated fresh messages (libsodium's crypto_auth), a lossy decorator for tests.
add_library(vine_bus src/message_bus.cpp src/message_checks.cpp src/lcm_log.cpp src/authentication.cpp src/lossy_bus.cpp)
add_library(vine::bus ALIAS vine_bus)
target_include_directories(vine_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vine_bus PUBLIC vine::lcmtypes lcm vine::vine PRIVATE PkgConfig::sodium vine_warnings)
