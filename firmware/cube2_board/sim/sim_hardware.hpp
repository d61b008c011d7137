// The host's simulated hardware layer of CUBE^2's board firmware (../board_core.hpp): the
// board's clock, UART, PWM outputs, encoder pins, current sense and inputs as plain variables
// that a simulation sets and reads. Encoder motion arrives as a count the motor has reached and
// is turned into the quadrature edges a real encoder gives, one after the other, fed to the
// same Encoders class the AVR's pin-change interrupts feed. No heap; host only (C++14 is
// enough, as for the core).
#ifndef CUBE2_SIM_HARDWARE_HPP
#define CUBE2_SIM_HARDWARE_HPP

#include <stddef.h>
#include <stdint.h>

#include "board_core.hpp"

namespace cube2 {

class SimHardware {
 public:
  SimHardware() { clear(); }
  /// Power-up: inputs idle, outputs zero, receive buffer empty, encoders at their states.
  void clear() {
    now_us_ = 0;
    rx_head_ = rx_tail_ = 0;
    rx_overflow_ = false;
    estop_open_ = false;
    limits_ = 0;
    for (uint8_t i = 0; i < kChannels; ++i) {
      level_[i] = 0;
      current_ma_[i] = 0;
      position_[i] = 0;
    }
    encoders_.reset();
  }

  // --- The hardware layer (pollBoard's side).
  uint32_t micros() const { return now_us_; }
  bool uartRead(uint8_t& b) {
    if (rx_head_ == rx_tail_) return false;
    b = rx_[rx_tail_];
    rx_tail_ = (rx_tail_ + 1) % kRxSize;
    return true;
  }
  void uartKick() {}
  void sample(TickInputs& in) {
    in.now_us = now_us_;
    for (uint8_t i = 0; i < kChannels; ++i) {
      in.counts[i] = encoders_.count(i);
      in.current_ma[i] = current_ma_[i];
    }
    in.encoder_errors = encoders_.takeErrors();
    in.estop_open = estop_open_;
    in.limits = limits_;
    in.rx_overflow = rx_overflow_;
    rx_overflow_ = false;
  }
  void setPwm(const int16_t* v) {
    for (uint8_t i = 0; i < kChannels; ++i) level_[i] = v[i];
  }
  void kickWatchdog() {}

  // --- The simulated world's side.
  void setTime(uint32_t us) { now_us_ = us; }
  /// A byte arriving at the UART; false (and the overflow flag) when the buffer is full.
  bool pushRx(uint8_t b) {
    const size_t next = (rx_head_ + 1) % kRxSize;
    if (next == rx_tail_) {
      rx_overflow_ = true;
      return false;
    }
    rx_[rx_head_] = b;
    rx_head_ = next;
    return true;
  }
  /// The quadrature state of position p (x4 counts): 00, 01, 11, 10.
  static uint8_t quadrature(int64_t p) {
    static const uint8_t kGray[4] = {0, 1, 3, 2};
    return kGray[static_cast<uint8_t>(p & 3)];
  }
  /// Where encoder ch is at power-up (in counts of the motor; the board counts from 0 there).
  void placeEncoder(uint8_t ch, int64_t position) {
    position_[ch] = position;
    encoders_.init(ch, quadrature(position));
  }
  /// Encoder ch moves to `position`: every edge on the way, in order. Returns the edges.
  long moveEncoder(uint8_t ch, int64_t position) {
    long edges = 0;
    while (position_[ch] != position) {
      position_[ch] += position > position_[ch] ? 1 : -1;
      encoders_.update(ch, quadrature(position_[ch]));
      ++edges;
    }
    return edges;
  }
  /// A glitch: the pins of encoder ch jump to state ab (both bits at once: an error).
  void glitchEncoder(uint8_t ch, uint8_t ab) { encoders_.update(ch, ab); }
  void setCurrent(uint8_t ch, int16_t ma) { current_ma_[ch] = ma; }
  void setEstopOpen(bool open) { estop_open_ = open; }
  void setLimits(uint8_t bits) { limits_ = bits; }

  /// The PWM level of channel ch as the timers would drive it (+-pwm_top).
  int16_t level(uint8_t ch) const { return level_[ch]; }
  Encoders& encoders() { return encoders_; }

 private:
  static const size_t kRxSize = 4096;
  uint32_t now_us_;
  uint8_t rx_[kRxSize];
  size_t rx_head_, rx_tail_;
  bool rx_overflow_, estop_open_;
  uint8_t limits_;
  int16_t level_[kChannels];
  int16_t current_ma_[kChannels];
  int64_t position_[kChannels];
  Encoders encoders_;
};

}  // namespace cube2

#endif  // CUBE2_SIM_HARDWARE_HPP
