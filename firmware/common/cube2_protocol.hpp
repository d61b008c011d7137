// CUBE^2 serial protocol, host <-> board (docs/drives.md "Serial board (CUBE²)"): COBS-framed
// frames with a version, a type, a sequence number, a body length and a CRC-16/CCITT-FALSE.
// Freestanding and header-only: compiled by the host (C++20) and by avr-g++ 5.4 (C++14) for
// the ATmega2560 alike, so it uses no standard library beyond <stdint.h>/<stddef.h>, no
// exceptions, no heap, no floating point.
//
// A frame before COBS:
//
//   offset  size  field
//   0       1     version (kProtocolVersion)
//   1       1     type (MessageType)
//   2       1     seq: per direction, +1 (mod 256) for every frame sent
//   3       1     n: body length (<= kMaxBody)
//   4       n     body, multi-byte fields little-endian
//   4+n     2     CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, not reflected, no final xor)
//                 over bytes 0 .. 3+n, high byte first
//
// On the wire: COBS(frame) then one 0x00 delimiter. A receiver collects bytes up to a 0x00 and
// decodes them; anything that fails (COBS, length, CRC, version) is dropped and counted, and the
// next 0x00 starts afresh: that is the resynchronisation after garbage. Empty frames (0x00 0x00)
// are ignored.
#ifndef CUBE2_PROTOCOL_HPP
#define CUBE2_PROTOCOL_HPP

#include <stddef.h>
#include <stdint.h>

namespace cube2 {
namespace proto {

const uint8_t kProtocolVersion = 1;
const uint8_t kChannels = 6;  ///< PWM channels and encoders of the board.
const uint8_t kHeader = 4;    ///< version, type, seq, n.
const uint8_t kCrcBytes = 2;
const uint8_t kMaxBody = 64;
const uint8_t kMaxFrame = kHeader + kMaxBody + kCrcBytes;  ///< 70 bytes before COBS.
/// COBS adds one byte per started 254 bytes; plus the delimiter.
const uint8_t kMaxWire = kMaxFrame + 1 + 1;

/// Message types: host -> board below 0x80, board -> host from 0x80.
enum MessageType {
  kHello = 0x01,     ///< Host: who are you? Starts the status stream. Body empty.
  kCommand = 0x02,   ///< Host: flags, six signed duties (kCommandBody).
  kReset = 0x03,     ///< Host: clear latched faults (kResetBody).
  kEstop = 0x04,     ///< Host: latch an emergency stop now. Body empty.
  kHelloAck = 0x81,  ///< Board: firmware and limits (kHelloAckBody).
  kStatus = 0x82,    ///< Board: every tick once streaming: counts, currents, inputs, faults.
  kHeartbeat = 0x83  ///< Board: every 100 ms until the host says hello.
};

// Command flags.
const uint8_t kCmdEnable = 0x01;  ///< Drive the duties; without it every output is zero.
const uint8_t kCmdEstop = 0x02;   ///< Latch an emergency stop (as kEstop).
// Reset flags.
const uint8_t kResetFaults = 0x01;  ///< Clear the latched faults whose cause is gone.
const uint8_t kResetCounts = 0x02;  ///< Zero the encoder counts.
// Board states.
const uint8_t kStateSafe = 1;     ///< A latched fault: outputs zero until a reset.
const uint8_t kStateReady = 2;    ///< No fault, not enabled: outputs zero.
const uint8_t kStateRunning = 3;  ///< Enabled: the commanded duties are driven.
// Fault bits (latched until a reset whose condition holds).
const uint16_t kFaultPowerOn = 0x0001;       ///< The board (re)started.
const uint16_t kFaultHostTimeout = 0x0002;   ///< No command from the host for host_timeout_ms.
const uint16_t kFaultEstopInput = 0x0004;    ///< The emergency-stop circuit opened.
const uint16_t kFaultEstopCommand = 0x0008;  ///< The host asked for an emergency stop.
const uint16_t kFaultOvercurrent = 0x0010;   ///< A channel over the current limit (mask in status).
const uint16_t kFaultWatchdog = 0x0020;      ///< The last restart was the watchdog's.
const uint16_t kFaultEncoder = 0x0040;       ///< An impossible quadrature step (info: drives on).
const uint16_t kFaultRxOverflow = 0x0080;    ///< The board's receive buffer overflowed (info).
/// Faults that hold the outputs at zero (the others are information).
const uint16_t kInhibitingFaults = kFaultPowerOn | kFaultHostTimeout | kFaultEstopInput |
                                   kFaultEstopCommand | kFaultOvercurrent | kFaultWatchdog;
// Input bits.
const uint8_t kInputEstopOpen = 0x01;  ///< Bit 0: the emergency-stop circuit is open.
/// Bits 1..6: limit input 1..6 tripped (input k at bit k).

// Body sizes.
const uint8_t kCommandBody = 1 + 2 * kChannels;  // 13
const uint8_t kResetBody = 1;
const uint8_t kHelloAckBody = 12;
const uint8_t kStatusBody = 4 + 1 + 1 + 2 + 1 + 1 + 1 + 4 * kChannels + 2 * kChannels;  // 47
const uint8_t kHeartbeatBody = 4 + 1 + 2;                                               // 7

/// Full scale of a duty: +-32767 is +-100 % (Q15); -32768 is read as -32767.
const int16_t kDutyFull = 32767;

// ---------------------------------------------------------------------------------------------
// CRC-16/CCITT-FALSE: width 16, poly 0x1021, init 0xFFFF, refin/refout false, xorout 0; check
// value of "123456789" 0x29B1. Byte-wise without a table; on the AVR avr-libc's hand-written
// _crc_xmodem_update (the same polynomial, not reflected), since the shifts by 12 and 5 below
// become bit-by-bit loops there (about 0.5 ms for a status frame at 16 MHz).
#if defined(__AVR__)
}  // namespace proto
}  // namespace cube2
#include <util/crc16.h>
namespace cube2 {
namespace proto {
/// One byte into the CRC-16/CCITT-FALSE register (poly 0x1021, MSB first).
inline uint16_t crc16Update(uint16_t crc, uint8_t b) {
  return _crc_xmodem_update(crc, b);
}
#else
inline uint16_t crc16Update(uint16_t crc, uint8_t b) {
  crc = static_cast<uint16_t>((crc >> 8) | (crc << 8));
  crc ^= b;
  crc ^= static_cast<uint16_t>((crc & 0xFFu) >> 4);
  crc ^= static_cast<uint16_t>(crc << 12);
  crc ^= static_cast<uint16_t>((crc & 0xFFu) << 5);
  return crc;
}
#endif
/// CRC-16/CCITT-FALSE of n bytes (init 0xFFFF; over a frame with its CRC: 0).
inline uint16_t crc16(const uint8_t* p, size_t n, uint16_t crc = 0xFFFF) {
  for (size_t i = 0; i < n; ++i) crc = crc16Update(crc, p[i]);
  return crc;
}

// ---------------------------------------------------------------------------------------------
// COBS (consistent overhead byte stuffing): no 0x00 in the output.
/// Encodes n bytes into out (room for n + n / 254 + 1); returns the encoded length.
inline size_t cobsEncode(const uint8_t* in, size_t n, uint8_t* out) {
  size_t code_at = 0, o = 1;
  uint8_t code = 1;
  for (size_t i = 0; i < n; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
    } else {
      out[o++] = in[i];
      if (++code == 0xFF) {  // a full block of 254 bytes
        out[code_at] = code;
        if (i + 1 == n) return o;  // it ends the data: no further code byte
        code_at = o++;
        code = 1;
      }
    }
  }
  out[code_at] = code;
  return o;
}
/// Decodes n COBS bytes (no delimiter) in place; returns the decoded length, or -1 when the
/// bytes are not COBS (a 0x00 inside, a code past the end).
inline int cobsDecodeInPlace(uint8_t* buf, size_t n) {
  size_t i = 0, o = 0;
  while (i < n) {
    const uint8_t code = buf[i];
    if (code == 0 || i + code > n) return -1;  // a block runs past the end
    ++i;
    for (uint8_t k = 1; k < code; ++k) {
      if (buf[i] == 0) return -1;
      buf[o++] = buf[i++];
    }
    if (code != 0xFF && i < n) buf[o++] = 0;
  }
  return static_cast<int>(o);
}

// ---------------------------------------------------------------------------------------------
// Little-endian fields.
/// Little-endian stores and loads of 16- and 32-bit fields.
inline void put16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void put32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
  p[2] = static_cast<uint8_t>(v >> 16);
  p[3] = static_cast<uint8_t>(v >> 24);
}
inline uint16_t get16(const uint8_t* p) {
  return static_cast<uint16_t>(p[0] | (static_cast<uint16_t>(p[1]) << 8));
}
inline uint32_t get32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

/// Builds the wire bytes of one frame (COBS and the delimiter) into out (kMaxWire bytes);
/// returns their number, 0 when the body is too long.
inline size_t encodeFrame(uint8_t type, uint8_t seq, const uint8_t* body, uint8_t n, uint8_t* out) {
  if (n > kMaxBody) return 0;
  uint8_t f[kMaxFrame];
  f[0] = kProtocolVersion;
  f[1] = type;
  f[2] = seq;
  f[3] = n;
  for (uint8_t i = 0; i < n; ++i) f[kHeader + i] = body[i];
  const uint16_t crc = crc16(f, kHeader + n);
  f[kHeader + n] = static_cast<uint8_t>(crc >> 8);
  f[kHeader + n + 1] = static_cast<uint8_t>(crc);
  const size_t k = cobsEncode(f, kHeader + n + kCrcBytes, out);
  out[k] = 0;
  return k + 1;
}

// ---------------------------------------------------------------------------------------------
// Bodies.
struct Command {
  uint8_t flags;
  int16_t duty[kChannels];  ///< Q15: kDutyFull = 100 %.
};
struct HelloAck {
  uint8_t protocol, fw_major, fw_minor, channels;
  uint16_t pwm_top;          ///< PWM counter top: duty 100 % = pwm_top counts.
  uint16_t tick_us;          ///< Status period (us).
  uint16_t host_timeout_ms;  ///< Host silence that latches kFaultHostTimeout.
  uint16_t current_limit_ma;
};
struct Status {
  uint32_t time_us;               ///< Board clock at the sample (wraps after 71.6 min).
  uint8_t ack_seq;                ///< seq of the last host frame the board acted on.
  uint8_t state;                  ///< kStateSafe, kStateReady, kStateRunning.
  uint16_t faults;                ///< Latched fault bits.
  uint8_t inputs;                 ///< kInputEstopOpen, limit inputs at bits 1..6.
  uint8_t overcurrent;            ///< Channels that tripped the current limit (bit i: channel i).
  uint8_t rx_errors;              ///< Frames the board dropped (mod 256).
  int32_t counts[kChannels];      ///< Encoder counts (x4 quadrature).
  int16_t current_ma[kChannels];  ///< Armature currents (mA), positive winding in.
};
struct Heartbeat {
  uint32_t time_us;
  uint8_t state;
  uint16_t faults;
};

/// Body of a command; its length.
inline uint8_t packCommand(const Command& c, uint8_t* b) {
  b[0] = c.flags;
  for (uint8_t i = 0; i < kChannels; ++i) put16(b + 1 + 2 * i, static_cast<uint16_t>(c.duty[i]));
  return kCommandBody;
}
/// A command from its body; false when the length is wrong.
inline bool unpackCommand(const uint8_t* b, uint8_t n, Command& c) {
  if (n != kCommandBody) return false;
  c.flags = b[0];
  for (uint8_t i = 0; i < kChannels; ++i) {
    int16_t d = static_cast<int16_t>(get16(b + 1 + 2 * i));
    if (d < -kDutyFull) d = -kDutyFull;
    c.duty[i] = d;
  }
  return true;
}
/// Body of a hello answer; its length.
inline uint8_t packHelloAck(const HelloAck& h, uint8_t* b) {
  b[0] = h.protocol;
  b[1] = h.fw_major;
  b[2] = h.fw_minor;
  b[3] = h.channels;
  put16(b + 4, h.pwm_top);
  put16(b + 6, h.tick_us);
  put16(b + 8, h.host_timeout_ms);
  put16(b + 10, h.current_limit_ma);
  return kHelloAckBody;
}
/// A hello answer from its body; false when the length is wrong.
inline bool unpackHelloAck(const uint8_t* b, uint8_t n, HelloAck& h) {
  if (n != kHelloAckBody) return false;
  h.protocol = b[0];
  h.fw_major = b[1];
  h.fw_minor = b[2];
  h.channels = b[3];
  h.pwm_top = get16(b + 4);
  h.tick_us = get16(b + 6);
  h.host_timeout_ms = get16(b + 8);
  h.current_limit_ma = get16(b + 10);
  return true;
}
/// Body of a status; its length.
inline uint8_t packStatus(const Status& s, uint8_t* b) {
  put32(b, s.time_us);
  b[4] = s.ack_seq;
  b[5] = s.state;
  put16(b + 6, s.faults);
  b[8] = s.inputs;
  b[9] = s.overcurrent;
  b[10] = s.rx_errors;
  for (uint8_t i = 0; i < kChannels; ++i) put32(b + 11 + 4 * i, static_cast<uint32_t>(s.counts[i]));
  for (uint8_t i = 0; i < kChannels; ++i)
    put16(b + 11 + 4 * kChannels + 2 * i, static_cast<uint16_t>(s.current_ma[i]));
  return kStatusBody;
}
/// A status from its body; false when the length is wrong.
inline bool unpackStatus(const uint8_t* b, uint8_t n, Status& s) {
  if (n != kStatusBody) return false;
  s.time_us = get32(b);
  s.ack_seq = b[4];
  s.state = b[5];
  s.faults = get16(b + 6);
  s.inputs = b[8];
  s.overcurrent = b[9];
  s.rx_errors = b[10];
  for (uint8_t i = 0; i < kChannels; ++i) s.counts[i] = static_cast<int32_t>(get32(b + 11 + 4 * i));
  for (uint8_t i = 0; i < kChannels; ++i)
    s.current_ma[i] = static_cast<int16_t>(get16(b + 11 + 4 * kChannels + 2 * i));
  return true;
}
/// Body of a heartbeat; its length.
inline uint8_t packHeartbeat(const Heartbeat& h, uint8_t* b) {
  put32(b, h.time_us);
  b[4] = h.state;
  put16(b + 5, h.faults);
  return kHeartbeatBody;
}
/// A heartbeat from its body; false when the length is wrong.
inline bool unpackHeartbeat(const uint8_t* b, uint8_t n, Heartbeat& h) {
  if (n != kHeartbeatBody) return false;
  h.time_us = get32(b);
  h.state = b[4];
  h.faults = get16(b + 5);
  return true;
}

// ---------------------------------------------------------------------------------------------
/// What the receiver made of a byte.
enum RxResult {
  kRxNone = 0,     ///< Byte taken, no frame complete (or an empty frame skipped).
  kRxFrame,        ///< A valid frame: frame() and body().
  kRxOverflow,     ///< More than kMaxWire bytes without a delimiter: dropped until the next.
  kRxBadCobs,      ///< Not COBS.
  kRxShort,        ///< Shorter than a header and a CRC.
  kRxBadLength,    ///< The length byte disagrees with the frame's size (truncated, merged).
  kRxBadCrc,       ///< CRC mismatch.
  kRxWrongVersion  ///< Valid CRC, another protocol version: version() and type() tell which.
};

/// Counters of a receiver.
struct RxCounters {
  uint32_t frames;  ///< Valid frames.
  uint32_t errors;  ///< Frames dropped (any reason below).
  uint32_t overflow, bad_cobs, short_frames, bad_length, bad_crc, wrong_version;
  uint32_t lost;   ///< Frames missing by their sequence numbers (gaps).
  uint32_t bytes;  ///< Bytes taken.
};

/// Collects bytes into frames; fixed storage, no heap.
class Receiver {
 public:
  Receiver() : n_(0), overflow_(false), have_seq_(false), last_seq_(0) { clearCounters(); }
  void clearCounters() {
    RxCounters z = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    c_ = z;
  }
  /// Takes one byte: stored (the common case, kept small enough to inline), or the end of a
  /// frame (finish()).
  RxResult push(uint8_t b) {
    ++c_.bytes;
    if (b != 0) {
      if (n_ < kMaxWire)
        buf_[n_++] = b;
      else
        overflow_ = true;
      return kRxNone;
    }
    return finish();
  }
  /// The delimiter: decodes and checks the frame so far.
  RxResult finish() {
    const uint8_t n = n_;
    const bool over = overflow_;
    n_ = 0;
    overflow_ = false;
    if (over) return fail(kRxOverflow, c_.overflow);
    if (n == 0) return kRxNone;
    const int d = cobsDecodeInPlace(buf_, n);
    if (d < 0) return fail(kRxBadCobs, c_.bad_cobs);
    if (d < kHeader + kCrcBytes) return fail(kRxShort, c_.short_frames);
    if (buf_[3] > kMaxBody || d != kHeader + buf_[3] + kCrcBytes)
      return fail(kRxBadLength, c_.bad_length);
    if (crc16(buf_, static_cast<size_t>(d)) != 0) return fail(kRxBadCrc, c_.bad_crc);
    if (buf_[0] != kProtocolVersion) return fail(kRxWrongVersion, c_.wrong_version);
    if (have_seq_) c_.lost += static_cast<uint8_t>(buf_[2] - last_seq_ - 1);
    have_seq_ = true;
    last_seq_ = buf_[2];
    ++c_.frames;
    return kRxFrame;
  }
  /// The last frame (valid, or of a wrong version): fields.
  uint8_t version() const { return buf_[0]; }
  uint8_t type() const { return buf_[1]; }
  uint8_t seq() const { return buf_[2]; }
  uint8_t bodyLength() const { return buf_[3]; }
  const uint8_t* body() const { return buf_ + kHeader; }
  /// Forgets the sequence (the next frame starts a new count), e.g. after a reconnection.
  void resetSequence() { have_seq_ = false; }
  /// Frames and errors counted so far.
  const RxCounters& counters() const { return c_; }

 private:
  RxResult fail(RxResult r, uint32_t& counter) {
    ++counter;
    ++c_.errors;
    return r;
  }
  uint8_t buf_[kMaxWire];
  uint8_t n_;
  bool overflow_, have_seq_;
  uint8_t last_seq_;
  RxCounters c_;
};

}  // namespace proto
}  // namespace cube2

#endif  // CUBE2_PROTOCOL_HPP
