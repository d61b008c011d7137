// The AVR start-up code both firmwares share (firmware/cube2_board/avr, firmware/tilt_drive/avr):
// the reset cause (MCUSR) kept in avr_reset_cause and the watchdog stopped in .init3, before the
// C runtime clears .bss and calls main (avr-libc's advice after a watchdog restart, whose
// watchdog would otherwise stay on at its shortest period). Include it in one translation unit
// of a firmware (its avr/main.cpp): it defines the variable and the function.
#ifndef AVR_STARTUP_HPP
#define AVR_STARTUP_HPP

#include <avr/io.h>
#include <avr/wdt.h>
#include <stdint.h>

/// MCUSR at this reset (WDRF, BORF, EXTRF, PORF); .noinit: the start-up code does not clear it.
uint8_t avr_reset_cause __attribute__((section(".noinit")));

/// Reads and clears MCUSR, stops the watchdog: runs in .init3, before main.
extern "C" void avr_startup_init3() __attribute__((naked, used, section(".init3")));
extern "C" void avr_startup_init3() {
  avr_reset_cause = MCUSR;
  MCUSR = 0;
  wdt_disable();
}

#endif  // AVR_STARTUP_HPP
