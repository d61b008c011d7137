# CUBE^2's board firmware for the ATmega2560 (Arduino Mega 2560), docs/drives.md "Serial board
# (CUBE²)": built with avr-g++ when it is installed (Debian gcc-avr and avr-libc,
# scripts/install-deps.sh). The portable core and the protocol are header-only and also tested
# on the host (tests/test_firmware_*.cpp, tests/test_serial_*.cpp).
find_program(AVR_GXX avr-g++)
find_program(AVR_SIZE avr-size)
find_program(AVR_OBJCOPY avr-objcopy)
set(CUBE2_BOARD_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cube2_board/avr/main.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/cube2_board/board_core.hpp
    ${CMAKE_CURRENT_SOURCE_DIR}/common/cube2_protocol.hpp
    ${CMAKE_CURRENT_SOURCE_DIR}/common/avr_startup.hpp)
if(AVR_GXX AND AVR_SIZE AND AVR_OBJCOPY)
  set(CUBE2_BOARD_ELF ${CMAKE_CURRENT_BINARY_DIR}/cube2_board.elf)
  set(CUBE2_BOARD_ELF ${CUBE2_BOARD_ELF} PARENT_SCOPE)
  set(build_args -DAVR_GXX=${AVR_GXX} -DAVR_SIZE=${AVR_SIZE} -DAVR_OBJCOPY=${AVR_OBJCOPY}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR})
  add_custom_command(OUTPUT ${CUBE2_BOARD_ELF} ${CMAKE_CURRENT_BINARY_DIR}/cube2_board.hex
    COMMAND ${CMAKE_COMMAND} ${build_args} -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR} -DQUIET=ON
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/avr_build.cmake
    DEPENDS ${CUBE2_BOARD_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/avr_build.cmake
    COMMENT "avr-g++: CUBE^2 board firmware (ATmega2560)")
  add_custom_target(cube2_board_firmware ALL DEPENDS ${CUBE2_BOARD_ELF})
  if(BUILD_TESTING)
    # Compiles the firmware afresh in a scratch folder and reports its flash and RAM (avr-size).
    add_test(NAME firmware.cube2_board_avr_build
      COMMAND ${CMAKE_COMMAND} ${build_args} -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/test-build
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/avr_build.cmake)
    set_tests_properties(firmware.cube2_board_avr_build PROPERTIES TIMEOUT 300)
  endif()
else()
  message(STATUS "avr-g++, avr-size or avr-objcopy not found: CUBE^2's board firmware is not "
                 "built and its AVR tests are skipped (scripts/install-deps.sh installs gcc-avr "
                 "avr-libc)")
endif()

# Sophia-3's table tilt drive (docs/drives.md "Table tilt drive (Sophia-3)") for the ATmega328P,
# a stand-in for the thesis's dsPIC30F3011: -Os; fails above the 31.5 KiB beside a 512-byte
# bootloader or 1.5 KiB of static RAM (of 2 KiB; the rest for the stack). Its core is tested on
# the host (tests/test_tilt_*.cpp).
if(AVR_GXX AND AVR_SIZE AND AVR_OBJCOPY)
  set(TILT_DRIVE_ELF ${CMAKE_CURRENT_BINARY_DIR}/tilt_drive.elf)
  set(TILT_DRIVE_ELF ${TILT_DRIVE_ELF} PARENT_SCOPE)
  set(tilt_args -DAVR_GXX=${AVR_GXX} -DAVR_SIZE=${AVR_SIZE} -DAVR_OBJCOPY=${AVR_OBJCOPY}
      -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DFW=tilt_drive -DMCU=atmega328p -DOPT=-Os
      -DFLASH=32768 -DFLASH_MAX=32256 -DRAM=2048 -DRAM_MAX=1536)
  add_custom_command(OUTPUT ${TILT_DRIVE_ELF} ${CMAKE_CURRENT_BINARY_DIR}/tilt_drive.hex
    COMMAND ${CMAKE_COMMAND} ${tilt_args} -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR} -DQUIET=ON
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/avr_build.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tilt_drive/avr/main.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/tilt_drive/tilt_core.hpp
            ${CMAKE_CURRENT_SOURCE_DIR}/common/avr_startup.hpp
            ${CMAKE_CURRENT_SOURCE_DIR}/cmake/avr_build.cmake
    COMMENT "avr-g++: Sophia-3 tilt drive firmware (ATmega328P)")
  add_custom_target(tilt_drive_firmware ALL DEPENDS ${TILT_DRIVE_ELF})
  if(BUILD_TESTING)
    add_test(NAME firmware.tilt_drive_avr_build
      COMMAND ${CMAKE_COMMAND} ${tilt_args} -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/tilt-test-build
              -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/avr_build.cmake)
    set_tests_properties(firmware.tilt_drive_avr_build PROPERTIES TIMEOUT 300)
  endif()
endif()

# simavr (Debian simavr, libsimavr-dev): the firmwares' ELFs in simulated AVRs (common/simavr/):
# CUBE^2's board in an ATmega2560 with its UART on a pseudo-terminal, for its integration test
# (tests/test_firmware_simavr.cpp) and the cube2_simavr program; the tilt drive in an ATmega328P
# (tilt_drive/simavr/tilt_avr.hpp, tests/test_tilt_simavr.cpp).
find_path(SIMAVR_INCLUDE_DIR simavr/sim_avr.h)
find_library(SIMAVR_LIBRARY simavr)
if(SIMAVR_INCLUDE_DIR AND SIMAVR_LIBRARY)
  add_library(avr_sim STATIC common/simavr/avr_sim.cpp)
  target_include_directories(avr_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common/simavr)
  target_include_directories(avr_sim SYSTEM PRIVATE ${SIMAVR_INCLUDE_DIR})
  target_link_libraries(avr_sim PUBLIC ${SIMAVR_LIBRARY} PRIVATE cablekit_warnings)
  add_library(cube2_simavr_board STATIC cube2_board/simavr/avr_board.cpp)
  target_include_directories(cube2_simavr_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cube2_board/simavr)
  target_include_directories(cube2_simavr_board SYSTEM PRIVATE ${SIMAVR_INCLUDE_DIR})
  target_link_libraries(cube2_simavr_board PUBLIC avr_sim PRIVATE cablekit_warnings)
  add_executable(cube2_simavr cube2_board/simavr/main.cpp)
  target_link_libraries(cube2_simavr PRIVATE cube2_simavr_board cablekit_warnings)
else()
  message(STATUS "simavr not found (simavr/sim_avr.h, libsimavr): the firmware's simavr test is "
                 "skipped (scripts/install-deps.sh installs simavr libsimavr-dev)")
endif()
