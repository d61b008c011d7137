// CUBE^2's board firmware (the AVR build, firmware/cube2_board/avr/) in simavr: the ELF loaded
// into a simulated ATmega2560 at 16 MHz whose UART0 is bridged to a pseudo-terminal of its own
// (openpty; no fixed path), its PWM registers and pins readable, its inputs settable. Time is the
// AVR's: run() executes the firmware for a span of simulated time, moving bytes between the UART
// and the pty as it goes. Host-side test code (docs/drives.md "Serial board (CUBE²)").
#pragma once

#include <cstdint>
#include <deque>
#include <string>

#include "avr_sim.hpp"

struct avr_irq_t;

namespace cube2 {

class AvrBoard {
 public:
  /// Loads the ELF (throws std::runtime_error naming it when it cannot be read).
  explicit AvrBoard(const std::string& elf);
  ~AvrBoard();
  AvrBoard(const AvrBoard&) = delete;
  AvrBoard& operator=(const AvrBoard&) = delete;

  /// The pseudo-terminal's slave: the board's serial port.
  const std::string& ptyName() const { return pty_; }
  /// Runs the firmware for `us` microseconds of simulated time.
  void run(double us);
  /// Runs until `bytes` more bytes have come from the pty into the UART (or `max_us` passed).
  void runUntilReceived(std::uint64_t bytes, double max_us);
  /// Simulated time (s) since reset.
  double time() const { return sim_.time(); }
  /// Bytes the firmware sent / received through UART0 so far.
  std::uint64_t bytesSent() const { return sent_; }
  std::uint64_t bytesReceived() const { return received_; }

  /// A 16-bit register in data space (OCR1A = 0x88, ...), an 8-bit one.
  std::uint16_t reg16(std::uint16_t addr) const { return sim_.reg16(addr); }
  std::uint8_t reg8(std::uint16_t addr) const { return sim_.reg8(addr); }
  /// OCR of PWM output k (0..11: ch0 IN1, ch0 IN2, ch1 IN1, ...), per the firmware's pin table.
  std::uint16_t ocr(int k) const;
  /// Channel ch's signed level: OCR(IN1) - OCR(IN2).
  int level(int ch) const { return ocr(2 * ch) - ocr(2 * ch + 1); }
  /// Drives an input pin from outside ('C', 0 = the e-stop input; 'K', 0..7 = encoders 0..3).
  void setPin(char port, int bit, bool high) { sim_.setPin(port, bit, high); }
  /// The firmware crashed or stopped.
  bool crashed() const { return sim_.crashed(); }
  int cpuState() const { return sim_.cpuState(); }
  unsigned pc() const { return sim_.pc(); }

 private:
  static void onUartOutput(avr_irq_t* irq, std::uint32_t value, void* self);
  static void onXon(avr_irq_t* irq, std::uint32_t value, void* self);
  static void onXoff(avr_irq_t* irq, std::uint32_t value, void* self);
  void pump();

  avrsim::AvrSim sim_;
  int master_ = -1, slave_ = -1;
  std::string pty_;
  bool xon_ = true;
  std::deque<std::uint8_t> to_avr_, to_host_;
  std::uint64_t sent_ = 0, received_ = 0;
};

}  // namespace cube2
