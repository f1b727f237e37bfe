# The valve board: the protocol codec and the board logic (plain C99).
#  - Inside the Vine build: vine::valve_board for the host, which vine::nodes uses for the
#    protocol and the tests run as the fake board. With -DVINE_FIRMWARE_AVR=ON the Vine build
#    also cross-builds the firmware image (an external project with the AVR toolchain).
#  - On its own, for the board (docs/valve_board_protocol.md, "Building and flashing"):
#      cmake -S firmware/valve_board -B build-avr -DCMAKE_TOOLCHAIN_FILE=firmware/valve_board/avr-toolchain.cmake
#      cmake --build build-avr && cmake --build build-avr --target flash   # avrdude
cmake_minimum_required(VERSION 3.22)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(vine_valve_board_firmware C)
  set(VB_MCU atmega2560 CACHE STRING "avr-gcc -mmcu")
  set(VB_F_CPU 16000000UL CACHE STRING "CPU clock [Hz]")
  set(VB_BAUD 115200UL CACHE STRING "host link baud rate (vine-valves serial.baud)")
  set(VB_PORT /dev/ttyACM0 CACHE STRING "avrdude -P")
  set(VB_PROGRAMMER wiring CACHE STRING "avrdude -c (wiring: the Mega's stk500v2 boot loader)")
  add_executable(valve_board.elf vb_protocol.c valve_board.c avr/main.c)
  target_compile_options(valve_board.elf PRIVATE -mmcu=${VB_MCU} -Os -std=c99 -Wall -Wextra -Werror
                         -ffunction-sections -fdata-sections)
  target_compile_definitions(valve_board.elf PRIVATE F_CPU=${VB_F_CPU} VB_BAUD=${VB_BAUD})
  target_link_options(valve_board.elf PRIVATE -mmcu=${VB_MCU} -Wl,--gc-sections)
  add_custom_command(TARGET valve_board.elf POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O ihex -R .eeprom valve_board.elf valve_board.hex
    COMMAND ${CMAKE_SIZE} --mcu=${VB_MCU} -C valve_board.elf
    BYPRODUCTS valve_board.hex)
  add_custom_target(flash
    COMMAND avrdude -p ${VB_MCU} -c ${VB_PROGRAMMER} -P ${VB_PORT} -b 115200 -D -U flash:w:valve_board.hex:i
    DEPENDS valve_board.elf USES_TERMINAL)
  return()
endif()

add_library(vine_valve_board STATIC vb_protocol.c valve_board.c)
add_library(vine::valve_board ALIAS vine_valve_board)
set_target_properties(vine_valve_board PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_include_directories(vine_valve_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(vine_valve_board PRIVATE -Wall -Wextra -Wpedantic)

option(VINE_FIRMWARE_AVR "Also cross-build the valve board firmware (needs gcc-avr, avr-libc)" OFF)
if(VINE_FIRMWARE_AVR)
  include(ExternalProject)
  ExternalProject_Add(valve_board_avr
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
    BINARY_DIR ${CMAKE_BINARY_DIR}/firmware-avr
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${CMAKE_CURRENT_SOURCE_DIR}/avr-toolchain.cmake -DCMAKE_BUILD_TYPE=MinSizeRel
    INSTALL_COMMAND ""
    BUILD_ALWAYS TRUE)
endif()
