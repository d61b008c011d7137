// The portable core of CUBE^2's board firmware (docs/drives.md "Serial board (CUBE²)"): the
// serial protocol (firmware/common/cube2_protocol.hpp), encoder counting from quadrature edges,
// signed PWM levels from the host's duties, the current limit, and the board's own safety: every
// output at zero when the host has been silent for 50 ms, when the emergency-stop input opens or
// the host asks for a stop, latched until a reset command. Header-only and freestanding (C++14,
// no standard library, no heap, no exceptions, no floating point): the AVR build
// (firmware/cube2_board/avr/) and the host's simulated board compile the same code.
//
// The hardware layer is a class with these members, used by pollBoard() (a template, no
// virtual calls):
//   uint32_t micros();                 board clock (us, wraps)
//   bool uartRead(uint8_t& b);         one received byte; false when none is waiting
//   void uartKick();                   bytes are waiting in core.tx: start sending them
//   void sample(TickInputs& in);       counts (a consistent snapshot), currents, inputs
//   void setPwm(const int16_t* level); signed levels in [-pwm_top, pwm_top], one per channel
//   void kickWatchdog();               the main loop is alive
#ifndef CUBE2_BOARD_CORE_HPP
#define CUBE2_BOARD_CORE_HPP

#include <stddef.h>
#include <stdint.h>

#include "cube2_protocol.hpp"

namespace cube2 {

#if defined(__GNUC__)
#define CUBE2_ALWAYS_INLINE inline __attribute__((always_inline))
/// Compiler barrier: memory accesses are not moved across it (the ring's bytes and its indices,
/// shared with the transmit interrupt; volatile orders only the volatile accesses).
#define CUBE2_BARRIER() __asm__ __volatile__("" ::: "memory")
#else
#define CUBE2_ALWAYS_INLINE inline
#define CUBE2_BARRIER() ((void)0)
#endif

const uint8_t kFirmwareMajor = 1;
const uint8_t kFirmwareMinor = 0;
const uint8_t kChannels = proto::kChannels;

/// Settings of the board (compiled in; the host reads them from the hello answer).
struct BoardConfig {
  uint16_t pwm_top;           ///< PWM top: 799 (20 kHz fast PWM at 16 MHz, 800 levels).
  uint16_t tick_us;           ///< Tick (status) period: 1000 us.
  uint16_t host_timeout_ms;   ///< Host silence after which the outputs go to zero: 50 ms.
  uint16_t current_limit_ma;  ///< Current limit per channel: 2000 mA (the L298N's 2 A).
  uint16_t current_trip_ms;   ///< Over the limit this long trips; over twice the limit at once.
  uint16_t heartbeat_ms;      ///< Heartbeat period before the host says hello: 100 ms.
};
inline BoardConfig defaultBoardConfig() {
  BoardConfig c = {799, 1000, 50, 2000, 20, 100};
  return c;
}

/// One sample of the board's inputs, taken at every tick.
struct TickInputs {
  uint32_t now_us;
  int32_t counts[kChannels];
  uint8_t encoder_errors;  ///< Channels that saw an impossible step since the last tick.
  int16_t current_ma[kChannels];
  bool estop_open;   ///< The emergency-stop circuit is open (a button pressed, a wire cut).
  uint8_t limits;    ///< Limit inputs 1..6 at bits 0..5.
  bool rx_overflow;  ///< The receive buffer overflowed since the last tick (bytes lost).
};

// ---------------------------------------------------------------------------------------------
/// Quadrature decoding, x4: every edge of A or B counts. Channel state AB = (A << 1) | B;
/// forward is 00 -> 01 -> 11 -> 10 -> 00. Both bits changing at once is impossible for a real
/// encoder read fast enough: counted as an error, the count unchanged.
class Encoders {
 public:
  Encoders() { reset(); }
  void reset() {
    errors_ = 0;
    for (uint8_t i = 0; i < kChannels; ++i) {
      count_[i] = 0;
      ab_[i] = 0;
    }
  }
  /// The step from prev to next: +1, -1, 0 (no change) or 2 (impossible).
  static int8_t step(uint8_t prev, uint8_t next) {
    // index (prev << 2) | next
    static const int8_t kTable[16] = {0, 1, -1, 2, -1, 0, 2, 1, 1, 2, 0, -1, 2, -1, 1, 0};
    return kTable[((prev & 3u) << 2) | (next & 3u)];
  }
  /// The state at start-up (no count).
  void init(uint8_t ch, uint8_t ab) { ab_[ch] = ab & 3u; }
  /// A new AB state of channel ch (from a pin-change interrupt). Interrupt context on the AVR.
  void update(uint8_t ch, uint8_t ab) {
    ab &= 3u;
    const int8_t s = step(ab_[ch], ab);
    ab_[ch] = ab;
    if (s == 2)
      errors_ = static_cast<uint8_t>(errors_ | (1u << ch));
    else
      count_[ch] = count_[ch] + s;
  }
  int32_t count(uint8_t ch) const { return count_[ch]; }
  uint8_t state(uint8_t ch) const { return ab_[ch]; }
  /// Channels with an impossible step since the last call; clears them.
  uint8_t takeErrors() {
    const uint8_t e = errors_;
    errors_ = 0;
    return e;
  }

 private:
  volatile int32_t count_[kChannels];
  volatile uint8_t ab_[kChannels];
  volatile uint8_t errors_;
};

// ---------------------------------------------------------------------------------------------
/// The board's state machine and protocol endpoint.
class BoardCore {
 public:
  BoardCore() { boot(defaultBoardConfig(), 0, false); }

  /// Power-up: every output zero, kFaultPowerOn latched (and kFaultWatchdog after a watchdog
  /// restart), heartbeats until the host says hello.
  void boot(const BoardConfig& cfg, uint32_t now_us, bool watchdog_restart) {
    cfg_ = cfg;
    // Divisions once (a 32-bit one costs about 40 us on the AVR).
    trip_ticks_ = static_cast<uint16_t>((static_cast<uint32_t>(cfg.current_trip_ms) * 1000u) /
                                        (cfg.tick_us ? cfg.tick_us : 1));
    timeout_us_ = static_cast<uint32_t>(cfg.host_timeout_ms) * 1000u;
    state_ = proto::kStateSafe;
    faults_ = static_cast<uint16_t>(proto::kFaultPowerOn |
                                    (watchdog_restart ? proto::kFaultWatchdog : 0));
    overcurrent_ = 0;
    streaming_ = false;
    last_cmd_us_ = now_us;
    last_tick_us_ = now_us;
    next_heartbeat_us_ = now_us;
    ticked_ = false;
    ack_seq_ = 0;
    tx_seq_ = 0;
    tx_head_ = 0;
    tx_tail_ = 0;
    tx_dropped_ = 0;
    rx_ = proto::Receiver();
    for (uint8_t i = 0; i < kChannels; ++i) {
      pwm_[i] = 0;
      over_ms_[i] = 0;
      zero_[i] = 0;
      last_.counts[i] = 0;
      last_.current_ma[i] = 0;
    }
    last_.now_us = now_us;
    last_.encoder_errors = 0;
    last_.estop_open = false;
    last_.limits = 0;
    last_.rx_overflow = false;
    pwm_changed_ = true;
  }

  /// One received byte at time now_us (main loop, not interrupt context).
  void receive(uint8_t b, uint32_t now_us) {
    const proto::RxResult r = rx_.push(b);
    if (r == proto::kRxWrongVersion && rx_.type() == proto::kHello) {
      sendHelloAck();  // in our version: the host learns which one we speak
      return;
    }
    if (r != proto::kRxFrame) return;
    const uint8_t* body = rx_.body();
    const uint8_t n = rx_.bodyLength();
    switch (rx_.type()) {
      case proto::kHello:
        streaming_ = true;
        // The silence clock starts with the stream; while the outputs run only commands feed it.
        if (state_ != proto::kStateRunning) last_cmd_us_ = now_us;
        sendHelloAck();
        sendStatus();  // the last sample at once: the host need not wait a tick
        break;
      case proto::kCommand: {
        proto::Command c;
        if (!proto::unpackCommand(body, n, c)) return;
        ack_seq_ = rx_.seq();
        last_cmd_us_ = now_us;
        if (c.flags & proto::kCmdEstop) latch(proto::kFaultEstopCommand);
        if (faults_ & proto::kInhibitingFaults) {
          state_ = proto::kStateSafe;
          zeroOutputs();
        } else if (c.flags & proto::kCmdEnable) {
          state_ = proto::kStateRunning;
          for (uint8_t i = 0; i < kChannels; ++i) setLevel(i, level(c.duty[i]));
        } else {
          state_ = proto::kStateReady;
          zeroOutputs();
        }
        break;
      }
      case proto::kReset: {
        if (n != proto::kResetBody) return;
        ack_seq_ = rx_.seq();
        reset(body[0]);
        break;
      }
      case proto::kEstop:
        ack_seq_ = rx_.seq();
        latch(proto::kFaultEstopCommand);
        break;
      default:
        break;  // a board message or unknown type: ignored
    }
  }

  /// True when tick() is due at now_us.
  bool tickDue(uint32_t now_us) const {
    return static_cast<uint32_t>(now_us - last_tick_us_) >= cfg_.tick_us;
  }

  /// Every tick_us: the safety checks on the sample, then the status (or a heartbeat).
  void tick(const TickInputs& in) {
    const uint32_t now = in.now_us;
    last_tick_us_ = ticked_ ? static_cast<uint32_t>(last_tick_us_ + cfg_.tick_us) : now;
    if (static_cast<uint32_t>(now - last_tick_us_) >= cfg_.tick_us) last_tick_us_ = now;  // late
    ticked_ = true;
    last_ = in;
    if (in.estop_open) latch(proto::kFaultEstopInput);
    // Host silence: zero at the first tick from which the next would be past the timeout; armed
    // by the stream and by running outputs (a host that enabled them without a hello).
    const uint32_t silence = static_cast<uint32_t>(now - last_cmd_us_);
    if ((streaming_ || state_ == proto::kStateRunning) && silence + cfg_.tick_us > timeout_us_)
      latch(proto::kFaultHostTimeout);
    const uint16_t trip_ticks = trip_ticks_;
    for (uint8_t i = 0; i < kChannels; ++i) {
      const int16_t c = in.current_ma[i];
      const uint16_t a = static_cast<uint16_t>(c < 0 ? -static_cast<int32_t>(c) : c);
      if (a > cfg_.current_limit_ma) {
        if (over_ms_[i] < 0xFFFF) ++over_ms_[i];
      } else {
        over_ms_[i] = 0;
      }
      if (over_ms_[i] >= trip_ticks ||
          static_cast<uint32_t>(a) > 2u * static_cast<uint32_t>(cfg_.current_limit_ma)) {
        overcurrent_ |= static_cast<uint8_t>(1u << i);
        latch(proto::kFaultOvercurrent);
      }
    }
    if (in.encoder_errors) faults_ |= proto::kFaultEncoder;
    if (in.rx_overflow) faults_ |= proto::kFaultRxOverflow;
    if (streaming_) {
      sendStatus();
    } else if (static_cast<int32_t>(now - next_heartbeat_us_) >= 0) {
      next_heartbeat_us_ = now + static_cast<uint32_t>(cfg_.heartbeat_ms) * 1000u;
      sendHeartbeat();
    }
  }

  /// The PWM levels (signed, +-pwm_top) and whether they changed since the last call.
  const int16_t* pwm() const { return pwm_; }
  /// True when the PWM levels changed since the last call (the hardware layer writes them then).
  bool takePwmChanged() {
    const bool c = pwm_changed_;
    pwm_changed_ = false;
    return c;
  }

  // Transmit ring: the hardware layer takes bytes (interrupt context on the AVR).
  /// True when the transmit ring is empty.
  bool txEmpty() const { return tx_head_ == tx_tail_; }
  /// Takes the next byte to transmit into b; false when there is none.
  CUBE2_ALWAYS_INLINE bool txPop(uint8_t& b) {
    const uint8_t tail = tx_tail_;
    if (tx_head_ == tail) return false;
    CUBE2_BARRIER();  // the byte is read after the index that shows it
    b = tx_[tail];
    tx_tail_ = static_cast<uint8_t>(tail + 1);
    return true;
  }

  /// The board's state: proto::kStateSafe, kStateReady or kStateRunning.
  uint8_t state() const { return state_; }
  /// The latched fault bits (proto::kFault*).
  uint16_t faults() const { return faults_; }
  /// Bit i: channel i tripped its current limit.
  uint8_t overcurrentMask() const { return overcurrent_; }
  /// True once the host said hello: statuses every tick instead of heartbeats.
  bool streaming() const { return streaming_; }
  /// The receiver's counters (frames, errors by kind).
  const proto::RxCounters& rxCounters() const { return rx_.counters(); }
  /// Frames the full transmit ring dropped.
  uint32_t txDropped() const { return tx_dropped_; }
  /// The configuration the board runs with.
  const BoardConfig& config() const { return cfg_; }

 private:
  /// round(|duty| pwm_top / 32768) with the duty's sign: within a count of duty pwm_top / 32767,
  /// and no division (a 32-bit one costs about 40 us on the AVR, six of them per command).
  int16_t level(int16_t duty) const {
    const uint32_t a = static_cast<uint32_t>(duty < 0 ? -static_cast<int32_t>(duty) : duty);
    const int16_t m = static_cast<int16_t>((a * cfg_.pwm_top + 16384u) >> 15);
    return duty < 0 ? static_cast<int16_t>(-m) : m;
  }
  void setLevel(uint8_t i, int16_t v) {
    if (pwm_[i] != v) pwm_changed_ = true;
    pwm_[i] = v;
  }
  void zeroOutputs() {
    for (uint8_t i = 0; i < kChannels; ++i) setLevel(i, 0);
  }
  void latch(uint16_t f) {
    faults_ |= f;
    if (faults_ & proto::kInhibitingFaults) {
      state_ = proto::kStateSafe;
      zeroOutputs();
    }
  }
  void reset(uint8_t flags) {
    if (flags & proto::kResetFaults) {
      uint16_t keep = 0;
      if (last_.estop_open) keep |= proto::kFaultEstopInput;
      uint8_t still = 0;
      for (uint8_t i = 0; i < kChannels; ++i) {
        const int16_t c = last_.current_ma[i];
        const uint16_t a = static_cast<uint16_t>(c < 0 ? -static_cast<int32_t>(c) : c);
        if (a > cfg_.current_limit_ma) still |= static_cast<uint8_t>(1u << i);
      }
      if (still) keep |= proto::kFaultOvercurrent;
      faults_ &= keep;
      overcurrent_ = still;
      for (uint8_t i = 0; i < kChannels; ++i) over_ms_[i] = 0;
      last_cmd_us_ = last_.now_us;  // the host is here
    }
    if (flags & proto::kResetCounts)
      for (uint8_t i = 0; i < kChannels; ++i) zero_[i] = last_.counts[i];
    zeroOutputs();  // a reset never starts the drives: an enabled command must follow
    state_ = (faults_ & proto::kInhibitingFaults) ? proto::kStateSafe : proto::kStateReady;
  }
  /// Encodes the frame straight into the transmit ring in one pass (CRC and COBS as the bytes
  /// go: no intermediate copies, which cost a third of a tick on the AVR); the same bytes as
  /// proto::encodeFrame (tests compare them).
  void send(uint8_t type, const uint8_t* body, uint8_t n) {
    if (n > proto::kMaxBody) return;
    uint8_t head = tx_head_;
    const uint8_t room = static_cast<uint8_t>(255u - static_cast<uint8_t>(head - tx_tail_));
    // COBS of 6 + n bytes (< 254: one code byte per zero at most) plus the delimiter.
    if (static_cast<uint16_t>(proto::kHeader + n + proto::kCrcBytes + 2) > room) {
      ++tx_dropped_;  // no room: the whole frame is dropped, never a part
      return;
    }
    Cobs c(tx_, head);
    const uint8_t hdr[proto::kHeader] = {proto::kProtocolVersion, type, tx_seq_, n};
    uint16_t crc = 0xFFFF;
    for (uint8_t i = 0; i < proto::kHeader; ++i) {
      crc = proto::crc16Update(crc, hdr[i]);
      c.put(hdr[i]);
    }
    for (uint8_t i = 0; i < n; ++i) {
      crc = proto::crc16Update(crc, body[i]);
      c.put(body[i]);
    }
    c.put(static_cast<uint8_t>(crc >> 8));
    c.put(static_cast<uint8_t>(crc));
    head = c.end();
    tx_[head++] = 0;
    ++tx_seq_;
    CUBE2_BARRIER();  // the frame's bytes are in the ring before the index that shows them
    tx_head_ = head;  // published whole: the transmitter never sees a part of the frame
  }
  /// COBS into the ring, the code byte's slot reserved and filled when its block ends (frames
  /// are shorter than a 254-byte block).
  struct Cobs {
    uint8_t* ring;
    uint8_t head, code_at, code;
    Cobs(uint8_t* r, uint8_t h) : ring(r), head(static_cast<uint8_t>(h + 1)), code_at(h), code(1) {}
    void put(uint8_t b) {
      if (b == 0) {
        ring[code_at] = code;
        code_at = head++;
        code = 1;
      } else {
        ring[head++] = b;
        ++code;
      }
    }
    uint8_t end() {
      ring[code_at] = code;
      return head;
    }
  };
  void sendHelloAck() {
    proto::HelloAck h;
    h.protocol = proto::kProtocolVersion;
    h.fw_major = kFirmwareMajor;
    h.fw_minor = kFirmwareMinor;
    h.channels = kChannels;
    h.pwm_top = cfg_.pwm_top;
    h.tick_us = cfg_.tick_us;
    h.host_timeout_ms = cfg_.host_timeout_ms;
    h.current_limit_ma = cfg_.current_limit_ma;
    uint8_t b[proto::kHelloAckBody];
    send(proto::kHelloAck, b, proto::packHelloAck(h, b));
  }
  void sendStatus() {
    proto::Status s;
    s.time_us = last_.now_us;
    s.ack_seq = ack_seq_;
    s.state = state_;
    s.faults = faults_;
    s.inputs = static_cast<uint8_t>((last_.estop_open ? proto::kInputEstopOpen : 0) |
                                    ((last_.limits & 0x3Fu) << 1));
    s.overcurrent = overcurrent_;
    s.rx_errors = static_cast<uint8_t>(rx_.counters().errors);
    for (uint8_t i = 0; i < kChannels; ++i) {
      s.counts[i] = static_cast<int32_t>(static_cast<uint32_t>(last_.counts[i]) -
                                         static_cast<uint32_t>(zero_[i]));
      s.current_ma[i] = last_.current_ma[i];
    }
    uint8_t b[proto::kStatusBody];
    send(proto::kStatus, b, proto::packStatus(s, b));
  }
  void sendHeartbeat() {
    proto::Heartbeat h;
    h.time_us = last_.now_us;
    h.state = state_;
    h.faults = faults_;
    uint8_t b[proto::kHeartbeatBody];
    send(proto::kHeartbeat, b, proto::packHeartbeat(h, b));
  }

  BoardConfig cfg_;
  uint8_t state_;
  uint16_t faults_;
  uint8_t overcurrent_;
  bool streaming_, ticked_, pwm_changed_;
  uint32_t last_cmd_us_, last_tick_us_, next_heartbeat_us_, timeout_us_;
  uint16_t trip_ticks_;
  uint8_t ack_seq_, tx_seq_;
  proto::Receiver rx_;
  TickInputs last_;
  int16_t pwm_[kChannels];
  uint16_t over_ms_[kChannels];
  int32_t zero_[kChannels];
  uint8_t tx_[256];
  volatile uint8_t tx_head_, tx_tail_;
  uint32_t tx_dropped_;
};

/// One pass of the firmware's main loop on any hardware layer: every waiting byte into the core,
/// the tick when due, the PWM when it changed, the transmitter started.
template <class Hardware>
inline void pollBoard(BoardCore& core, Hardware& hw) {
  uint8_t b;
  const uint32_t now = hw.micros();
  while (hw.uartRead(b)) core.receive(b, now);
  if (core.tickDue(now)) {
    TickInputs in;
    hw.sample(in);
    core.tick(in);
    hw.kickWatchdog();
  }
  if (core.takePwmChanged()) hw.setPwm(core.pwm());
  if (!core.txEmpty()) hw.uartKick();
}

}  // namespace cube2

#endif  // CUBE2_BOARD_CORE_HPP
