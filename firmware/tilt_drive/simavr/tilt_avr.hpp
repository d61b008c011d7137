// Sophia-3's tilt drive firmware as built for the ATmega328P (firmware/tilt_drive/avr/) in
// simavr (firmware/common/simavr/avr_sim.hpp), one firmware cycle at a time: the four inputs on
// their pins (in the pins' own polarity, avr/main.cpp), the bridge's duties from timer 1's
// compare registers and outputs, the LED from PORTB, the core's state and fault from the
// firmware's RAM (its `tilt_core` object). Host-side test code (docs/drives.md "Table tilt drive
// (Sophia-3)").
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "../tilt_core.hpp"
#include "avr_sim.hpp"

namespace tilt {

/// The tilt drive's AVR image in a simulated ATmega328P at 16 MHz.
class TiltAvr {
 public:
  // ATmega328P data addresses (datasheet, register summary) and the pins of avr/main.cpp.
  static constexpr std::uint16_t kTccr1a = 0x80, kTccr1b = 0x81, kIcr1 = 0x86, kOcr1a = 0x88,
                                 kOcr1b = 0x8A, kPortb = 0x25, kDdrb = 0x24, kPind = 0x29;
  static constexpr std::uint8_t kCom1a1 = 0x80, kCom1b1 = 0x20, kLedBit = 5;
  // TiltCore's members in its RAM image: TiltConfig (3 x uint16_t), state_, fault_, duty_
  // (byte offsets 6, 7, 8; avr-gcc packs to 1 byte, the host's layout is the same one).
  static constexpr long kStateOffset = 6, kFaultOffset = 7, kDutyOffset = 8;

  /// Loads `elf` with `power_up` on the pins from the first instruction on, and runs the
  /// start-up until the firmware's first cycle is due (throws naming what is missing).
  TiltAvr(const std::string& elf, const TiltInputs& power_up) : sim_(elf, "atmega328p", 16e6) {
    core_ = sim_.dataSymbol("tilt_core");
    tick_ = sim_.dataSymbol("_ZN12_GLOBAL__N_18tick_dueE");  // (anonymous)::tick_due
    if (core_ < 0 || tick_ < 0)
      throw std::runtime_error(elf + ": no symbol tilt_core or tick_due (not the tilt drive?)");
    setInputs(power_up);
    toNextCycle();
  }

  /// The inputs (logical sense) on the pins: a limit pressed reads high (normally-closed
  /// switch), a direction commanded low (the selector's contact to ground).
  void setInputs(const TiltInputs& in) {
    sim_.setPin('D', 2, in.limit0);
    sim_.setPin('D', 3, in.limit60);
    sim_.setPin('D', 4, !in.down);
    sim_.setPin('D', 5, !in.up);
  }
  /// One firmware cycle with `in`: the pins set, then run until the next cycle is due (the
  /// timer's interrupt), when this one has finished. False when the CPU stopped or no cycle
  /// came within 2 ms.
  bool cycle(const TiltInputs& in) {
    setInputs(in);
    return toNextCycle();
  }

  /// CTRL_A, CTRL_B as the pins see them: the compare value while its output is connected.
  std::uint16_t ctrlA() const { return (sim_.reg8(kTccr1a) & kCom1a1) ? sim_.reg16(kOcr1a) : 0; }
  std::uint16_t ctrlB() const { return (sim_.reg8(kTccr1a) & kCom1b1) ? sim_.reg16(kOcr1b) : 0; }
  bool led() const { return (sim_.reg8(kPortb) >> kLedBit) & 1u; }
  /// The core's state, fault and duty in the firmware's RAM.
  std::uint8_t state() const { return sim_.reg8(static_cast<std::uint16_t>(core_ + kStateOffset)); }
  std::uint8_t fault() const { return sim_.reg8(static_cast<std::uint16_t>(core_ + kFaultOffset)); }
  std::uint16_t duty() const { return sim_.reg16(static_cast<std::uint16_t>(core_ + kDutyOffset)); }
  /// Simulated time (s) at which the present cycle became due.
  double cycleTime() const { return due_at_; }
  avrsim::AvrSim& sim() { return sim_; }
  const avrsim::AvrSim& sim() const { return sim_; }

 private:
  bool toNextCycle() {
    const std::uint16_t flag = static_cast<std::uint16_t>(tick_);
    const std::uint64_t end = sim_.cycles() + 32000;  // 2 ms: four cycle periods
    while (sim_.reg8(flag) != 0 && sim_.cycles() < end)
      if (!sim_.step()) return false;
    while (sim_.reg8(flag) == 0 && sim_.cycles() < end)
      if (!sim_.step()) return false;
    due_at_ = sim_.time();
    return sim_.reg8(flag) != 0;
  }

  avrsim::AvrSim sim_;
  long core_ = -1, tick_ = -1;
  double due_at_ = 0;
};

}  // namespace tilt
