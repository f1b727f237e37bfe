# Fuzz targets for every decoder on every channel, every configuration loader, the log
# reader and both serial protocols (docs/fuzzing.md).
#  - In the ordinary build each target links standalone_main.cpp and ctest replays its seed
#    corpus through it (fuzz_seeds_*): the targets build, and the seeds pass their checks.
#  - With VINE_FUZZ_ENGINE=libfuzzer (clang; scripts/fuzz.sh) they are libFuzzer binaries,
#    built with the whole project under AddressSanitizer and UndefinedBehaviorSanitizer.
set(VINE_FUZZ_ENGINE standalone CACHE STRING "standalone (replay files) or libfuzzer (clang -fsanitize=fuzzer)")
set_property(CACHE VINE_FUZZ_ENGINE PROPERTY STRINGS standalone libfuzzer)
if(VINE_FUZZ_ENGINE STREQUAL "libfuzzer" AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "VINE_FUZZ_ENGINE=libfuzzer needs clang (scripts/fuzz.sh sets CXX=clang++-14)")
endif()

add_library(vine_fuzz_support STATIC input_file.cpp fuzz_key.cpp)
target_include_directories(vine_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vine_fuzz_support PUBLIC vine::bus PRIVATE vine_warnings)
if(VINE_FUZZ_ENGINE STREQUAL "standalone")
  add_library(vine_fuzz_main STATIC standalone_main.cpp)
  target_link_libraries(vine_fuzz_main PRIVATE vine_warnings)
endif()

# vine_add_fuzz_target(NAME SOURCE [DEFINITION D] LIBRARIES...): the executable fuzz_NAME.
function(vine_add_fuzz_target name source)
  cmake_parse_arguments(PARSE_ARGV 2 fuzz "" "DEFINITION" "")
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE vine_fuzz_support ${fuzz_UNPARSED_ARGUMENTS} vine_warnings)
  if(fuzz_DEFINITION)
    target_compile_definitions(fuzz_${name} PRIVATE ${fuzz_DEFINITION})
  endif()
  if(VINE_FUZZ_ENGINE STREQUAL "libfuzzer")
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_link_libraries(fuzz_${name} PRIVATE vine_fuzz_main)
  endif()
  set_property(GLOBAL APPEND PROPERTY VINE_FUZZ_TARGETS ${name})
endfunction()

vine_add_fuzz_target(bus_messages bus_messages_fuzz.cpp vine::bus)
vine_add_fuzz_target(authenticated_bus authenticated_bus_fuzz.cpp vine::bus)
vine_add_fuzz_target(lcm_log lcm_log_fuzz.cpp vine::bus)
vine_add_fuzz_target(valve_link_host valve_link_host_fuzz.cpp vine::nodes vine::valve_board)
vine_add_fuzz_target(valve_board valve_board_fuzz.cpp vine::valve_board)
vine_add_fuzz_target(bno055 bno055_fuzz.cpp vine::nodes)
vine_add_fuzz_target(serial_tracker serial_tracker_fuzz.cpp vine::tracker_node)
# The configuration loaders: one source, one target per loader (config_loader_fuzz.cpp's table).
set(VINE_FUZZ_CONFIG_LOADERS robot servo camera_yaml camera_xml scenario physics jacobian_calibration
    valves imu launch csv CACHE INTERNAL "the loaders config_loader_fuzz.cpp knows")
add_library(vine_fuzz_config_loaders OBJECT config_loader_fuzz.cpp)
target_link_libraries(vine_fuzz_config_loaders PRIVATE vine_fuzz_support vine::io vine::scenario_yaml vine::visp vine::app vine::process_config vine_launcher vine_warnings)
foreach(loader IN LISTS VINE_FUZZ_CONFIG_LOADERS)
  vine_add_fuzz_target(config_${loader} config_loader_name.cpp DEFINITION VINE_FUZZ_LOADER="${loader}"
                       vine_fuzz_config_loaders vine::io vine::scenario_yaml vine::visp vine::app vine::process_config vine_launcher)
endforeach()

add_executable(vine_fuzz_seeds seed_corpus.cpp)
target_link_libraries(vine_fuzz_seeds PRIVATE vine_fuzz_support vine::nodes vine::tracker_node vine::valve_board
                      CLI11::CLI11 vine_warnings)
