# Builds CUBE^2's board firmware with avr-g++ and reports its flash and RAM use (avr-size).
# -O2, not -Os: at -Os the ATmega2560 at 16 MHz builds a status frame too slowly to send one
# every millisecond while commands come in (simavr: 163 statuses in 202 ms at -Os, 204 at -O2;
# docs/drives.md); flash is no constraint (10 KB of 256 KB).
# cmake -DAVR_GXX=... -DAVR_SIZE=... -DAVR_OBJCOPY=... -DSOURCE_DIR=firmware -DOUT_DIR=... -P this
# Fails when the compiler warns (-Werror) or the image does not fit the ATmega2560: flash above
# 256 KiB less the 8 KiB bootloader, or static RAM above 6 KiB of the 8 KiB (2 KiB for the stack).
# Another firmware sets FW (its folder under firmware/ and the image's name), MCU, OPT, FLASH
# (bytes), FLASH_MAX, RAM, RAM_MAX: Sophia-3's tilt drive on the ATmega328P (firmware/CMakeLists.txt).
if(NOT FW)
  set(FW cube2_board)
  set(MCU atmega2560)
  set(OPT -O2)
  set(FLASH 262144)
  set(FLASH_MAX 253952)
  set(RAM 8192)
  set(RAM_MAX 6144)
endif()
file(MAKE_DIRECTORY ${OUT_DIR})
set(elf ${OUT_DIR}/${FW}.elf)
execute_process(
  COMMAND ${AVR_GXX} -std=c++14 -mmcu=${MCU} -DF_CPU=16000000UL ${OPT} -Wall -Wextra -Werror
          -pedantic -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections
          -fdata-sections -Wl,--gc-sections -I${SOURCE_DIR}/common -I${SOURCE_DIR}/${FW}
          ${SOURCE_DIR}/${FW}/avr/main.cpp -o ${elf}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "avr-g++ failed (${rc}):\n${out}${err}")
endif()
execute_process(COMMAND ${AVR_OBJCOPY} -O ihex -R .eeprom ${elf} ${OUT_DIR}/${FW}.hex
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
math(EXPR flash_pm "${flash} * 1000 / ${FLASH}")
math(EXPR ram_pm "${ram} * 1000 / ${RAM}")
math(EXPR flash_kib "${FLASH} / 1024")
math(EXPR ram_kib "${RAM} / 1024")
if(NOT QUIET)
  message(STATUS "${FW}.elf (${MCU}): flash ${flash} bytes (.text ${text} + .data ${data}; "
                 "${flash_pm} per mille of ${flash_kib} KiB), RAM ${ram} bytes (.data ${data} + "
                 ".bss ${bss} + .noinit ${noinit}; ${ram_pm} per mille of ${ram_kib} KiB)")
endif()
if(flash GREATER FLASH_MAX)
  message(FATAL_ERROR "flash ${flash} bytes: over the ${FLASH_MAX} bytes left beside the bootloader")
endif()
if(ram GREATER RAM_MAX)
  message(FATAL_ERROR "static RAM ${ram} bytes: over ${RAM_MAX}, too little left for the stack")
endif()
