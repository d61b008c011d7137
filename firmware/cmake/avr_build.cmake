# Builds CUBE^2's board firmware with avr-g++ and reports its flash and RAM use (avr-size).
# -O2, not -Os: at -Os the ATmega2560 at 16 MHz builds a status frame too slowly to send one
# every millisecond while commands come in (simavr: 163 statuses in 202 ms at -Os, 204 at -O2;
# docs/drives.md); flash is no constraint (10 KB of 256 KB).
# cmake -DAVR_GXX=... -DAVR_SIZE=... -DAVR_OBJCOPY=... -DSOURCE_DIR=firmware -DOUT_DIR=... -P this
# Fails when the compiler warns (-Werror) or the image does not fit the ATmega2560: flash above
# 256 KiB less the 8 KiB bootloader, or static RAM above 6 KiB of the 8 KiB (2 KiB for the stack).
file(MAKE_DIRECTORY ${OUT_DIR})
set(elf ${OUT_DIR}/cube2_board.elf)
execute_process(
  COMMAND ${AVR_GXX} -std=c++14 -mmcu=atmega2560 -DF_CPU=16000000UL -O2 -Wall -Wextra -Werror
          -pedantic -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections
          -fdata-sections -Wl,--gc-sections -I${SOURCE_DIR}/common -I${SOURCE_DIR}/cube2_board
          ${SOURCE_DIR}/cube2_board/avr/main.cpp -o ${elf}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "avr-g++ failed (${rc}):\n${out}${err}")
endif()
execute_process(COMMAND ${AVR_OBJCOPY} -O ihex -R .eeprom ${elf} ${OUT_DIR}/cube2_board.hex
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "avr-objcopy failed: ${err}")
endif()
execute_process(COMMAND ${AVR_SIZE} -A ${elf} RESULT_VARIABLE rc OUTPUT_VARIABLE sizes)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "avr-size failed")
endif()
foreach(section text data bss noinit)
  set(${section} 0)
  if(sizes MATCHES "\n\\.${section} +([0-9]+)")
    set(${section} ${CMAKE_MATCH_1})
  endif()
endforeach()
math(EXPR flash "${text} + ${data}")
math(EXPR ram "${data} + ${bss} + ${noinit}")
math(EXPR flash_pm "${flash} * 1000 / 262144")
math(EXPR ram_pm "${ram} * 1000 / 8192")
if(NOT QUIET)
  message(STATUS "cube2_board.elf (ATmega2560): flash ${flash} bytes (.text ${text} + .data ${data}; "
                 "${flash_pm} per mille of 256 KiB), RAM ${ram} bytes (.data ${data} + .bss ${bss} + "
                 ".noinit ${noinit}; ${ram_pm} per mille of 8 KiB)")
endif()
if(flash GREATER 253952)
  message(FATAL_ERROR "flash ${flash} bytes: over the 248 KiB left beside the bootloader")
endif()
if(ram GREATER 6144)
  message(FATAL_ERROR "static RAM ${ram} bytes: over 6 KiB, too little left for the stack")
endif()
