// A firmware's ELF in a simulated AVR (Debian's simavr), for the host-side tests of both
// firmwares (firmware/cube2_board/simavr/, firmware/tilt_drive/simavr/): loading, running in
// simulated time (never the wall clock), the data space and the pins from outside, the ELF's
// symbols. docs/drives.md "What is tested, and against what".
#pragma once

#include <cstdint>
#include <map>
#include <string>

struct avr_t;

namespace avrsim {

/// One simulated AVR running one firmware.
class AvrSim {
 public:
  /// Loads `elf` into a new `mcu` ("atmega2560", "atmega328p") at `hz`; throws
  /// std::runtime_error naming the file or the part when either cannot be had.
  AvrSim(const std::string& elf, const char* mcu, double hz);
  ~AvrSim();
  AvrSim(const AvrSim&) = delete;
  AvrSim& operator=(const AvrSim&) = delete;

  /// Executes one instruction (with the peripherals' time); false once the CPU stopped.
  bool step();
  /// Runs for `us` microseconds of simulated time (less if the CPU stops).
  void run(double us);
  /// CPU cycles since reset; simulated time (s) since reset.
  std::uint64_t cycles() const;
  double time() const;
  double frequency() const { return hz_; }

  /// A byte and a 16-bit little-endian word of data space (I/O registers at their data
  /// addresses: OCR1A = 0x88, PORTB = 0x25).
  std::uint8_t reg8(std::uint16_t addr) const;
  std::uint16_t reg16(std::uint16_t addr) const;
  /// Drives an input pin from outside: what the pin reads whatever its pull-up.
  void setPin(char port, int bit, bool high);
  /// Data-space address of a variable of the ELF (its symbol, e.g. "avr_reset_cause"), or -1.
  long dataSymbol(const std::string& name) const;

  /// The CPU stopped (done or crashed); its state and program counter.
  bool crashed() const;
  int cpuState() const;
  unsigned pc() const;
  /// The simavr core, for peripherals wired by the caller (a UART).
  avr_t* core() const { return avr_; }

 private:
  avr_t* avr_ = nullptr;
  double hz_;
  int state_ = 0;
  std::uint8_t ext_mask_[16] = {}, ext_value_[16] = {};
  std::map<std::string, long> data_symbols_;
};

}  // namespace avrsim
