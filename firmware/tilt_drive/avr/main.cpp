// Sophia-3's table tilt drive firmware, the ATmega328P hardware layer (Arduino Uno, 16 MHz)
// around the portable core (../tilt_core.hpp). The thesis's drive runs on a dsPIC30F3011
// (4.10, 5.5); no dsPIC compiler is packaged for Debian, so this build for a small AVR stands in
// for it (same logic, same inputs and outputs). Pins and build: docs/drives.md "Table tilt drive
// (Sophia-3)".
//
//   INHBT0     0 deg limit switch   PD2 (D2)  pull-up, normally-closed contact to GND:
//   INHBT1     60 deg limit switch  PD3 (D3)  high = pressed (or the wire cut), thesis 5.5
//   INHBT_DIR0 selector: down       PD4 (D4)  pull-up, contact to GND: low = commanded
//   INHBT_DIR1 selector: up         PD5 (D5)  (negative logic, thesis 5.5)
//   CTRL_A     bridge, raises       OC1A PB1 (D9)   fast PWM, TOP = ICR1 = duty_full = 2000
//   CTRL_B     bridge, lowers       OC1B PB2 (D10)  (16 MHz / 2001 = 8.0 kHz); duty 0: the
//                                                   compare output off, the pin held low
//   LED_STATUS status LED           PB5 (D13)
//   reset microswitch               RESET (PC6): the only way out of emergency (thesis 4.10)
// The cycle: timer 2 in CTC at 2 kHz (16 MHz / 64 / 125); watchdog 15 ms.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>

#include "avr_startup.hpp"
#include "tilt_core.hpp"

namespace {

volatile bool tick_due = false;
ISR(TIMER2_COMPA_vect) {
  tick_due = true;
}

struct AvrHardware {
  void sample(tilt::TiltInputs& in) {
    const uint8_t d = PIND;
    in.limit0 = (d & _BV(PD2)) != 0;
    in.limit60 = (d & _BV(PD3)) != 0;
    in.down = (d & _BV(PD4)) == 0;
    in.up = (d & _BV(PD5)) == 0;
  }
  void setBridge(uint16_t a, uint16_t b) {
    // A zero duty disconnects its compare output (the pin's PORT bit, low, drives it): no
    // one-clock spike each period, the thesis's "zeroed and deactivated".
    uint8_t com = 0;
    if (a) com |= _BV(COM1A1);
    if (b) com |= _BV(COM1B1);
    OCR1A = a;
    OCR1B = b;
    TCCR1A = static_cast<uint8_t>(com | _BV(WGM11));
  }
  void setLed(bool on) {
    if (on)
      PORTB |= _BV(PB5);
    else
      PORTB &= static_cast<uint8_t>(~_BV(PB5));
  }
  void kickWatchdog() { wdt_reset(); }
};

void setup(const tilt::TiltConfig& cfg) {
  // Bridge outputs low before they are outputs; timer 1 mode 14 (fast PWM, TOP = ICR1), no
  // prescaler, compare outputs off.
  PORTB &= static_cast<uint8_t>(~(_BV(PB1) | _BV(PB2) | _BV(PB5)));
  TCCR1A = _BV(WGM11);
  TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS10);
  ICR1 = cfg.duty_full;
  OCR1A = 0;
  OCR1B = 0;
  DDRB |= _BV(PB1) | _BV(PB2) | _BV(PB5);
  // Inputs with pull-ups.
  DDRD &= static_cast<uint8_t>(~(_BV(PD2) | _BV(PD3) | _BV(PD4) | _BV(PD5)));
  PORTD |= _BV(PD2) | _BV(PD3) | _BV(PD4) | _BV(PD5);
  // The cycle: timer 2, CTC, 16 MHz / 64 / (124 + 1) = 2 kHz.
  TCCR2A = _BV(WGM21);
  TCCR2B = _BV(CS22);
  OCR2A = 124;
  TIMSK2 = _BV(OCIE2A);
}

}  // namespace

// The drive's state machine; global, so that its state is at a fixed address (simavr tests).
tilt::TiltCore tilt_core;

int main() {
  const tilt::TiltConfig cfg = tilt::defaultTiltConfig();
  tilt::TiltCore& core = tilt_core;
  // The reset switch (external reset) and power-up start in stand-by; the watchdog or a
  // brown-out in emergency, since the drive may have been in one before.
  if (avr_reset_cause & (_BV(WDRF) | _BV(BORF)))
    core.bootAfterFault(cfg);
  else
    core.boot(cfg);
  AvrHardware hw;
  setup(cfg);
  sei();
  wdt_enable(WDTO_15MS);
  for (;;) {
    while (!tick_due) {
    }
    tick_due = false;
    tilt::runTiltCycle(core, hw);
  }
}
