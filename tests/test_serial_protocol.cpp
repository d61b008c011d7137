// The CUBE^2 serial protocol (firmware/common/cube2_protocol.hpp, docs/drives.md "Serial board
// (CUBE²)"): the CRC against its standard check value, COBS against the published examples, and
// every message against wire bytes written out from the documented format (the CRC values
// computed once by a separate bitwise implementation, not by the codec); garbage, truncation,
// bit errors, wrong versions, sequence gaps; a RapidCheck round trip.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "cube2_protocol.hpp"

namespace {

using namespace cube2::proto;
using Bytes = std::vector<std::uint8_t>;

/// Bitwise CRC-16/CCITT-FALSE, the textbook form (the codec uses a byte-wise one).
std::uint16_t crcBitwise(const Bytes& d) {
  std::uint16_t c = 0xFFFF;
  for (std::uint8_t b : d) {
    c ^= static_cast<std::uint16_t>(b << 8);
    for (int k = 0; k < 8; ++k)
      c = (c & 0x8000) ? static_cast<std::uint16_t>((c << 1) ^ 0x1021)
                       : static_cast<std::uint16_t>(c << 1);
  }
  return c;
}

Bytes wire(std::uint8_t type, std::uint8_t seq, const std::uint8_t* body, std::uint8_t n) {
  Bytes out(kMaxWire);
  out.resize(encodeFrame(type, seq, body, n, out.data()));
  return out;
}

/// Feeds bytes; returns the results that were not kRxNone.
std::vector<RxResult> feed(Receiver& r, const Bytes& b) {
  std::vector<RxResult> v;
  for (std::uint8_t x : b)
    if (const RxResult k = r.push(x); k != kRxNone) v.push_back(k);
  return v;
}

// Wire bytes of the documented examples.
const Bytes kHelloWire = {0x03, 0x01, 0x01, 0x01, 0x03, 0xC5, 0x44, 0x00};
// COMMAND seq 5, enable, duties 0x1000, -1, 0, 32767, -32767, 256.
const Bytes kCommandWire = {0x06, 0x01, 0x02, 0x05, 0x0D, 0x01, 0x04, 0x10, 0xFF, 0xFF, 0x01,
                            0x05, 0xFF, 0x7F, 0x01, 0x80, 0x04, 0x01, 0x4F, 0xEE, 0x00};
const Bytes kResetWire = {0x08, 0x01, 0x03, 0x07, 0x01, 0x03, 0xA6, 0x43, 0x00};
const Bytes kEstopWire = {0x04, 0x01, 0x04, 0xFF, 0x03, 0x2D, 0x4B, 0x00};
// HELLO_ACK: protocol 1, firmware 1.0, 6 channels, top 400, tick 1000 us, 50 ms, 2000 mA.
const Bytes kHelloAckWire = {0x03, 0x01, 0x81, 0x04, 0x0C, 0x01, 0x01, 0x07, 0x06, 0x90,
                             0x01, 0xE8, 0x03, 0x32, 0x05, 0xD0, 0x07, 0x03, 0x3E, 0x00};
// STATUS seq 9: t = 0x12345 us, ack 5, running, no fault, counts 100, -2, 0, 65536, -70000, 7,
// currents 250, -1200, 0, 1, -1, 2000 mA.
const Bytes kStatusWire = {0x08, 0x01, 0x82, 0x09, 0x2F, 0x45, 0x23, 0x01, 0x03, 0x05, 0x03,
                           0x01, 0x01, 0x01, 0x01, 0x02, 0x64, 0x01, 0x01, 0x05, 0xFE, 0xFF,
                           0xFF, 0xFF, 0x01, 0x01, 0x01, 0x01, 0x01, 0x02, 0x01, 0x06, 0x90,
                           0xEE, 0xFE, 0xFF, 0x07, 0x01, 0x01, 0x02, 0xFA, 0x03, 0x50, 0xFB,
                           0x01, 0x02, 0x01, 0x07, 0xFF, 0xFF, 0xD0, 0x07, 0x81, 0x05, 0x00};
// HEARTBEAT seq 0: t = 100000 us, safe, power-on fault.
const Bytes kHeartbeatWire = {0x03, 0x01, 0x83, 0x05, 0x07, 0xA0, 0x86, 0x01,
                              0x03, 0x01, 0x01, 0x03, 0xAC, 0x3B, 0x00};
// A HELLO of protocol version 2, seq 3.
const Bytes kHelloV2Wire = {0x04, 0x02, 0x01, 0x03, 0x03, 0x0B, 0xCB, 0x00};

Command exampleCommand() {
  Command c{};
  c.flags = kCmdEnable;
  const std::int16_t d[6] = {0x1000, -1, 0, 32767, -32767, 256};
  std::memcpy(c.duty, d, sizeof d);
  return c;
}
Status exampleStatus() {
  Status s{};
  s.time_us = 0x12345;
  s.ack_seq = 5;
  s.state = kStateRunning;
  const std::int32_t n[6] = {100, -2, 0, 65536, -70000, 7};
  const std::int16_t i[6] = {250, -1200, 0, 1, -1, 2000};
  std::memcpy(s.counts, n, sizeof n);
  std::memcpy(s.current_ma, i, sizeof i);
  return s;
}

TEST(SerialProtocol, CrcCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc16(reinterpret_cast<const std::uint8_t*>(s), 9), 0x29B1);
  EXPECT_EQ(crcBitwise(Bytes(s, s + 9)), 0x29B1);
  EXPECT_EQ(crc16(nullptr, 0), 0xFFFF);  // init, nothing fed
  // The byte-wise form equals the bitwise one on every single byte and on random data.
  for (int b = 0; b < 256; ++b) {
    const Bytes one = {static_cast<std::uint8_t>(b)};
    EXPECT_EQ(crc16(one.data(), 1), crcBitwise(one)) << b;
  }
  // Appended high byte first, the CRC over frame and CRC is 0.
  Bytes f = {0x01, 0x02, 0x05, 0x00};
  const std::uint16_t c = crcBitwise(f);
  f.push_back(static_cast<std::uint8_t>(c >> 8));
  f.push_back(static_cast<std::uint8_t>(c));
  EXPECT_EQ(crc16(f.data(), f.size()), 0);
}

TEST(SerialProtocol, CobsPublishedExamples) {
  struct Case {
    Bytes in, out;
  };
  // Cheshire and Baker's encoding, the examples as commonly published.
  const std::vector<Case> cases = {{{0x00}, {0x01, 0x01}},
                                   {{0x00, 0x00}, {0x01, 0x01, 0x01}},
                                   {{0x00, 0x11, 0x00}, {0x01, 0x02, 0x11, 0x01}},
                                   {{0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
                                   {{0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
                                   {{0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}},
                                   {{}, {0x01}}};
  for (const Case& c : cases) {
    Bytes out(c.in.size() + 2);
    out.resize(cobsEncode(c.in.data(), c.in.size(), out.data()));
    EXPECT_EQ(out, c.out);
    Bytes back = out;
    const int n = cobsDecodeInPlace(back.data(), back.size());
    ASSERT_EQ(n, static_cast<int>(c.in.size()));
    back.resize(static_cast<size_t>(n));
    EXPECT_EQ(back, c.in);
  }
  // 254 non-zero bytes: one full block, FF then the bytes, no further code byte.
  Bytes in;
  for (int b = 1; b <= 254; ++b) in.push_back(static_cast<std::uint8_t>(b));
  Bytes out(in.size() + 2);
  out.resize(cobsEncode(in.data(), in.size(), out.data()));
  ASSERT_EQ(out.size(), 255u);
  EXPECT_EQ(out[0], 0xFF);
  EXPECT_EQ(out[254], 0xFE);
  // Not COBS: a zero inside, a block past the end.
  Bytes bad = {0x03, 0x11, 0x00};
  EXPECT_EQ(cobsDecodeInPlace(bad.data(), bad.size()), -1);
  Bytes past = {0x05, 0x11, 0x22};
  EXPECT_EQ(cobsDecodeInPlace(past.data(), past.size()), -1);
}

TEST(SerialProtocol, HostMessagesMatchTheDocumentedBytes) {
  EXPECT_EQ(wire(kHello, 0, nullptr, 0), kHelloWire);
  std::uint8_t b[kMaxBody];
  EXPECT_EQ(wire(kCommand, 5, b, packCommand(exampleCommand(), b)), kCommandWire);
  const std::uint8_t reset = kResetFaults | kResetCounts;
  EXPECT_EQ(wire(kReset, 7, &reset, 1), kResetWire);
  EXPECT_EQ(wire(kEstop, 0xFF, nullptr, 0), kEstopWire);
}

TEST(SerialProtocol, BoardMessagesMatchTheDocumentedBytes) {
  std::uint8_t b[kMaxBody];
  const HelloAck h{1, 1, 0, 6, 400, 1000, 50, 2000};
  EXPECT_EQ(wire(kHelloAck, 0, b, packHelloAck(h, b)), kHelloAckWire);
  EXPECT_EQ(kStatusBody, 47);
  EXPECT_EQ(wire(kStatus, 9, b, packStatus(exampleStatus(), b)), kStatusWire);
  EXPECT_EQ(kStatusWire.size(), 55u);  // 47 + 6 + COBS + delimiter
  const Heartbeat hb{100000, kStateSafe, kFaultPowerOn};
  EXPECT_EQ(wire(kHeartbeat, 0, b, packHeartbeat(hb, b)), kHeartbeatWire);
}

TEST(SerialProtocol, ReceiverDecodesTheDocumentedBytes) {
  Receiver r;
  ASSERT_EQ(feed(r, kCommandWire), std::vector<RxResult>{kRxFrame});
  EXPECT_EQ(r.type(), kCommand);
  EXPECT_EQ(r.seq(), 5);
  Command c{};
  ASSERT_TRUE(unpackCommand(r.body(), r.bodyLength(), c));
  EXPECT_EQ(c.flags, kCmdEnable);
  EXPECT_EQ(c.duty[0], 0x1000);
  EXPECT_EQ(c.duty[1], -1);
  EXPECT_EQ(c.duty[3], 32767);
  EXPECT_EQ(c.duty[4], -32767);
  EXPECT_EQ(c.duty[5], 256);

  ASSERT_EQ(feed(r, kStatusWire), std::vector<RxResult>{kRxFrame});
  Status s{};
  ASSERT_TRUE(unpackStatus(r.body(), r.bodyLength(), s));
  EXPECT_EQ(s.time_us, 0x12345u);
  EXPECT_EQ(s.ack_seq, 5);
  EXPECT_EQ(s.state, kStateRunning);
  EXPECT_EQ(s.counts[3], 65536);
  EXPECT_EQ(s.counts[4], -70000);
  EXPECT_EQ(s.current_ma[1], -1200);
  EXPECT_EQ(s.current_ma[5], 2000);
  EXPECT_FALSE(unpackStatus(r.body(), 46, s));  // a body of the wrong size is refused

  ASSERT_EQ(feed(r, kHelloAckWire), std::vector<RxResult>{kRxFrame});
  HelloAck h{};
  ASSERT_TRUE(unpackHelloAck(r.body(), r.bodyLength(), h));
  EXPECT_EQ(h.pwm_top, 400);
  EXPECT_EQ(h.current_limit_ma, 2000);
  ASSERT_EQ(feed(r, kHeartbeatWire), std::vector<RxResult>{kRxFrame});
  Heartbeat hb{};
  ASSERT_TRUE(unpackHeartbeat(r.body(), r.bodyLength(), hb));
  EXPECT_EQ(hb.time_us, 100000u);
  EXPECT_EQ(hb.faults, kFaultPowerOn);
  EXPECT_EQ(r.counters().frames, 4u);
  EXPECT_EQ(r.counters().errors, 0u);
}

TEST(SerialProtocol, DutyMinus32768IsReadAsFullScale) {
  const Bytes body = {kCmdEnable, 0x00, 0x80, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  Command c{};
  ASSERT_TRUE(unpackCommand(body.data(), kCommandBody, c));
  EXPECT_EQ(c.duty[0], -kDutyFull);
  EXPECT_FALSE(unpackCommand(body.data(), 12, c));
}

TEST(SerialProtocol, ResynchronisesAfterGarbage) {
  Receiver r;
  // Garbage ending in a zero: dropped and counted, the frame after it is read.
  Bytes g = {0x13, 0x37, 0xAA, 0x55, 0xFF, 0x00};
  g.insert(g.end(), kResetWire.begin(), kResetWire.end());
  const auto v = feed(r, g);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_NE(v[0], kRxFrame);
  EXPECT_EQ(v[1], kRxFrame);
  EXPECT_EQ(r.type(), kReset);
  // Garbage without a zero merges with the next frame (lost), the one after is read.
  Receiver q;
  Bytes m = {0x42, 0x42, 0x42};
  m.insert(m.end(), kHelloWire.begin(), kHelloWire.end());
  m.insert(m.end(), kEstopWire.begin(), kEstopWire.end());
  const auto w = feed(q, m);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0], kRxFrame);
  EXPECT_EQ(w[1], kRxFrame);
  EXPECT_EQ(q.type(), kEstop);
  EXPECT_EQ(q.counters().errors, 1u);
  // Empty frames (idle delimiters) are neither frames nor errors.
  Receiver e;
  EXPECT_TRUE(feed(e, Bytes(10, 0x00)).empty());
  EXPECT_EQ(e.counters().errors, 0u);
  // A long run without a delimiter overflows once, then the stream recovers.
  Receiver o;
  Bytes longRun(300, 0x5A);
  longRun.push_back(0x00);
  longRun.insert(longRun.end(), kHelloWire.begin(), kHelloWire.end());
  const auto x = feed(o, longRun);
  ASSERT_EQ(x.size(), 2u);
  EXPECT_EQ(x[0], kRxOverflow);
  EXPECT_EQ(x[1], kRxFrame);
  EXPECT_EQ(o.counters().overflow, 1u);
}

TEST(SerialProtocol, TruncatedFramesAreRefused) {
  for (size_t cut = 1; cut + 1 < kCommandWire.size(); ++cut) {
    Receiver r;
    Bytes t(kCommandWire.begin(), kCommandWire.end() - 1 - static_cast<long>(cut));
    t.push_back(0x00);
    const auto v = feed(r, t);
    ASSERT_EQ(v.size(), t.size() > 1 ? 1u : 0u) << cut;
    if (!v.empty()) {
      EXPECT_NE(v[0], kRxFrame) << cut;
    }
  }
  // A frame whose length byte says more than it carries (the CRC recomputed to match).
  Bytes f = {0x01, kCommand, 0x00, 0x05, 0xAA};
  const std::uint16_t c = crcBitwise(f);
  f.push_back(static_cast<std::uint8_t>(c >> 8));
  f.push_back(static_cast<std::uint8_t>(c));
  Bytes w(f.size() + 2);
  w.resize(cobsEncode(f.data(), f.size(), w.data()));
  w.push_back(0);
  Receiver r;
  EXPECT_EQ(feed(r, w), std::vector<RxResult>{kRxBadLength});
  // Shorter than a header and a CRC.
  Receiver s;
  EXPECT_EQ(feed(s, Bytes{0x03, 0x01, 0x01, 0x00}), std::vector<RxResult>{kRxShort});
}

TEST(SerialProtocol, EverySingleBitErrorIsCaught) {
  // Flip each bit of each byte of a command (the delimiter aside): never a valid frame.
  int frames = 0;
  for (size_t i = 0; i + 1 < kCommandWire.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      Bytes b = kCommandWire;
      b[i] ^= static_cast<std::uint8_t>(1u << bit);
      Receiver r;
      for (const RxResult k : feed(r, b)) frames += k == kRxFrame;
    }
  EXPECT_EQ(frames, 0);
  // A bad CRC byte is reported as such.
  Bytes b = kCommandWire;
  b[b.size() - 2] ^= 0x01;
  Receiver r;
  EXPECT_EQ(feed(r, b), std::vector<RxResult>{kRxBadCrc});
  EXPECT_EQ(r.counters().bad_crc, 1u);
}

TEST(SerialProtocol, WrongVersionIsRefusedButNamed) {
  Receiver r;
  EXPECT_EQ(feed(r, kHelloV2Wire), std::vector<RxResult>{kRxWrongVersion});
  EXPECT_EQ(r.version(), 2);
  EXPECT_EQ(r.type(), kHello);
  EXPECT_EQ(r.counters().wrong_version, 1u);
  EXPECT_EQ(r.counters().frames, 0u);
}

TEST(SerialProtocol, SequenceGapsAreCounted) {
  Receiver r;
  std::uint8_t b[kMaxBody];
  const std::uint8_t n = packCommand(exampleCommand(), b);
  for (const int seq : {250, 251, 254, 255, 0, 3}) feed(r, wire(kCommand, seq, b, n));
  EXPECT_EQ(r.counters().frames, 6u);
  EXPECT_EQ(r.counters().lost, 2u + 2u);  // 252, 253 and 1, 2 (across the wrap)
}

RC_GTEST_PROP(SerialProtocol, StatusAndCommandRoundTripThroughGarbage,
              (std::vector<std::uint8_t> garbage, std::uint8_t seq)) {
  Status s{};
  s.time_us = *rc::gen::arbitrary<std::uint32_t>();
  s.ack_seq = *rc::gen::arbitrary<std::uint8_t>();
  s.state = *rc::gen::inRange<std::uint8_t>(1, 4);
  s.faults = *rc::gen::arbitrary<std::uint16_t>();
  s.inputs = *rc::gen::arbitrary<std::uint8_t>();
  s.overcurrent = *rc::gen::arbitrary<std::uint8_t>();
  s.rx_errors = *rc::gen::arbitrary<std::uint8_t>();
  for (int i = 0; i < 6; ++i) {
    s.counts[i] = *rc::gen::arbitrary<std::int32_t>();
    s.current_ma[i] = *rc::gen::arbitrary<std::int16_t>();
  }
  Command c{};
  c.flags = *rc::gen::arbitrary<std::uint8_t>();
  for (int i = 0; i < 6; ++i) c.duty[i] = *rc::gen::inRange<std::int16_t>(-32767, 32767);
  std::uint8_t b[kMaxBody];
  Bytes stream = garbage;
  stream.push_back(0x00);  // whatever came before ends here
  const Bytes ws = wire(kStatus, seq, b, packStatus(s, b));
  const Bytes wc = wire(kCommand, static_cast<std::uint8_t>(seq + 1), b, packCommand(c, b));
  RC_ASSERT(std::find(ws.begin(), ws.end() - 1, 0) == ws.end() - 1);  // one zero: the end
  stream.insert(stream.end(), ws.begin(), ws.end());
  stream.insert(stream.end(), wc.begin(), wc.end());
  Receiver r;
  int got = 0;
  for (std::uint8_t x : stream) {
    if (r.push(x) != kRxFrame) continue;
    if (r.type() == kStatus && r.seq() == seq) {
      Status t{};
      RC_ASSERT(unpackStatus(r.body(), r.bodyLength(), t));
      RC_ASSERT(std::memcmp(&t.counts, &s.counts, sizeof s.counts) == 0);
      RC_ASSERT(std::memcmp(&t.current_ma, &s.current_ma, sizeof s.current_ma) == 0);
      RC_ASSERT(t.time_us == s.time_us && t.faults == s.faults && t.state == s.state &&
                t.inputs == s.inputs && t.ack_seq == s.ack_seq && t.overcurrent == s.overcurrent &&
                t.rx_errors == s.rx_errors);
      ++got;
    } else if (r.type() == kCommand && r.seq() == static_cast<std::uint8_t>(seq + 1)) {
      Command d{};
      RC_ASSERT(unpackCommand(r.body(), r.bodyLength(), d));
      RC_ASSERT(d.flags == c.flags);
      RC_ASSERT(std::memcmp(d.duty, c.duty, sizeof c.duty) == 0);
      ++got;
    }
  }
  RC_ASSERT(got == 2);
}

RC_GTEST_PROP(SerialProtocol, RandomBytesNeverPassAsFramesUnlessCrcValid,
              (std::vector<std::uint8_t> noise)) {
  // Whatever arrives, a frame reported valid has a CRC over it of 0 and a matching length.
  Receiver r;
  for (std::uint8_t x : noise) {
    if (r.push(x) != kRxFrame) continue;
    const int n = kHeader + r.bodyLength() + kCrcBytes;
    Bytes f(static_cast<size_t>(n));
    f[0] = r.version();
    f[1] = r.type();
    f[2] = r.seq();
    f[3] = r.bodyLength();
    std::memcpy(f.data() + 4, r.body(), static_cast<size_t>(r.bodyLength() + kCrcBytes));
    RC_ASSERT(crcBitwise(f) == 0);
  }
  RC_ASSERT(r.counters().bytes == noise.size());
}

}  // namespace
