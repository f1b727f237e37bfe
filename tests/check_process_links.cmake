# ctest ProcessLinks: the safety processes (vine-valves, vine-imu) link neither ViSP, nor
# OpenCV, nor the simulator. Reads the link closures CMake computed at configure
# time (cmake/VineLinkClosure.cmake; build/link_closures.txt) and fails naming each
# forbidden library a process links.
#   cmake -DCLOSURES=build/link_closures.txt -DTARGETS=process_valves,process_imu -P this
string(REPLACE "," ";" TARGETS "${TARGETS}")
file(STRINGS ${CLOSURES} lines)
set(failures "")
foreach(target ${TARGETS})
  set(found FALSE)
  foreach(line ${lines})
    if(line MATCHES "^${target}: (.*)$")
      set(found TRUE)
      string(REPLACE " " ";" libraries "${CMAKE_MATCH_1}")
      foreach(library ${libraries})
        if(library MATCHES "visp|opencv|^vine_sim$|^vine_sim_node$|^vine_scenario_yaml$")
          string(APPEND failures "  ${target} links ${library}\n")
        endif()
      endforeach()
    endif()
  endforeach()
  if(NOT found)
    string(APPEND failures "  ${target}: not in ${CLOSURES}\n")
  endif()
endforeach()
if(failures)
  message(FATAL_ERROR "a safety process links ViSP, OpenCV or the simulator:\n${failures}")
endif()
message(STATUS "${TARGETS}: no ViSP, no OpenCV, no simulator")
