// The portable core of CUBE^2's board firmware (firmware/cube2_board/board_core.hpp) on the
// simulated hardware layer: its state machine transition by transition, the 50 ms host
// silence, the emergency-stop input and command, the current limit, encoder counting against
// generated quadrature sequences, the duty-to-PWM mapping, the heartbeat and the status stream.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "board_core.hpp"
#include "sim_hardware.hpp"

namespace {

using namespace cube2;
using Bytes = std::vector<std::uint8_t>;

/// The core on simulated hardware, with the host's end of the link.
struct Bench {
  BoardCore core;
  SimHardware hw;
  proto::Receiver rx;  // host side
  std::uint8_t seq = 0;
  std::uint32_t now = 0;
  std::vector<proto::Status> status;
  std::vector<proto::Heartbeat> heartbeats;
  std::vector<proto::HelloAck> acks;

  Bench() {
    hw.setTime(0);
    core.boot(defaultBoardConfig(), 0, false);
  }
  void host(std::uint8_t type, const std::uint8_t* body = nullptr, std::uint8_t n = 0) {
    std::uint8_t w[proto::kMaxWire];
    const size_t k = proto::encodeFrame(type, seq++, body, n, w);
    for (size_t i = 0; i < k; ++i) hw.pushRx(w[i]);
    poll();
  }
  void command(bool enable, std::int16_t duty = 0, std::uint8_t extra = 0) {
    proto::Command c{};
    c.flags = static_cast<std::uint8_t>((enable ? proto::kCmdEnable : 0) | extra);
    for (auto& d : c.duty) d = duty;
    std::uint8_t b[proto::kMaxBody];
    host(proto::kCommand, b, proto::packCommand(c, b));
  }
  void reset(std::uint8_t flags = proto::kResetFaults) { host(proto::kReset, &flags, 1); }
  void hello() { host(proto::kHello); }
  /// The main loop and the host's reading of what the board sent.
  void poll() {
    pollBoard(core, hw);
    std::uint8_t b;
    while (core.txPop(b)) {
      if (rx.push(b) != proto::kRxFrame) continue;
      if (rx.type() == proto::kStatus) {
        proto::Status s{};
        proto::unpackStatus(rx.body(), rx.bodyLength(), s);
        status.push_back(s);
      } else if (rx.type() == proto::kHeartbeat) {
        proto::Heartbeat h{};
        proto::unpackHeartbeat(rx.body(), rx.bodyLength(), h);
        heartbeats.push_back(h);
      } else if (rx.type() == proto::kHelloAck) {
        proto::HelloAck a{};
        proto::unpackHelloAck(rx.body(), rx.bodyLength(), a);
        acks.push_back(a);
      }
    }
  }
  /// Time passes in steps of `step` us, the main loop running at each.
  void wait(std::uint32_t us, std::uint32_t step = 100) {
    for (std::uint32_t t = 0; t < us; t += step) {
      now += step;
      hw.setTime(now);
      poll();
    }
  }
  /// Hello, reset, enable at `duty`: running.
  void run(std::int16_t duty) {
    hello();
    reset();
    command(true, duty);
  }
  int level(int ch = 0) const { return hw.level(static_cast<std::uint8_t>(ch)); }
  const proto::Status& last() const { return status.back(); }
};

TEST(FirmwareCore, BootsSafeWithHeartbeatsUntilHello) {
  Bench b;
  EXPECT_EQ(b.core.state(), proto::kStateSafe);
  EXPECT_EQ(b.core.faults(), proto::kFaultPowerOn);
  b.wait(350000);
  // A heartbeat at once, then every 100 ms; no status before hello.
  ASSERT_EQ(b.heartbeats.size(), 4u);
  EXPECT_EQ(b.heartbeats[1].time_us - b.heartbeats[0].time_us, 100000u);
  EXPECT_EQ(b.heartbeats[0].faults, proto::kFaultPowerOn);
  EXPECT_TRUE(b.status.empty());
  // Enable before a reset: refused, outputs stay zero.
  b.command(true, 20000);
  EXPECT_EQ(b.core.state(), proto::kStateSafe);
  EXPECT_EQ(b.level(), 0);
  // A watchdog restart is told apart.
  BoardCore w;
  w.boot(defaultBoardConfig(), 0, true);
  EXPECT_EQ(w.faults(), proto::kFaultPowerOn | proto::kFaultWatchdog);
}

TEST(FirmwareCore, HelloIsAnsweredWithLimitsThenAStatusEveryTick) {
  Bench b;
  b.wait(1000);
  b.hello();
  ASSERT_EQ(b.acks.size(), 1u);
  EXPECT_EQ(b.acks[0].protocol, proto::kProtocolVersion);
  EXPECT_EQ(b.acks[0].fw_major, kFirmwareMajor);
  EXPECT_EQ(b.acks[0].channels, 6);
  EXPECT_EQ(b.acks[0].pwm_top, 799);
  EXPECT_EQ(b.acks[0].tick_us, 1000);
  EXPECT_EQ(b.acks[0].host_timeout_ms, 50);
  EXPECT_EQ(b.acks[0].current_limit_ma, 2000);
  ASSERT_EQ(b.status.size(), 1u);  // the last sample at once
  b.command(false);
  b.wait(10000);
  EXPECT_EQ(b.status.size(), 11u);
  for (size_t i = 2; i < b.status.size(); ++i)
    EXPECT_EQ(b.status[i].time_us - b.status[i - 1].time_us, 1000u);
  EXPECT_EQ(b.rx.counters().lost, 0u);
  EXPECT_EQ(b.heartbeats.size(), 1u);  // no more heartbeats once streaming
  // A hello in another protocol version is answered in ours.
  Bench v;
  const Bytes hello2 = {0x04, 0x02, 0x01, 0x03, 0x03, 0x0B, 0xCB, 0x00};
  for (auto x : hello2) v.hw.pushRx(x);
  v.poll();
  ASSERT_EQ(v.acks.size(), 1u);
  EXPECT_FALSE(v.core.streaming());
}

TEST(FirmwareCore, StateMachineEveryTransition) {
  // From each state, each event: the state after it (S safe, R ready, U running).
  enum Ev { Enable, Disable, Reset, Estop, EstopFlag, InputOpen, Silence, Overcurrent };
  struct Row {
    const char* from;
    Ev ev;
    std::uint8_t to;
  };
  const std::uint8_t S = proto::kStateSafe, R = proto::kStateReady, U = proto::kStateRunning;
  const std::vector<Row> table = {
      {"safe", Enable, S},       {"safe", Disable, S},     {"safe", Reset, R},
      {"safe", Estop, S},        {"safe", EstopFlag, S},   {"safe", InputOpen, S},
      {"safe", Silence, S},      {"safe", Overcurrent, S}, {"ready", Enable, U},
      {"ready", Disable, R},     {"ready", Reset, R},      {"ready", Estop, S},
      {"ready", EstopFlag, S},   {"ready", InputOpen, S},  {"ready", Silence, S},
      {"ready", Overcurrent, S}, {"running", Enable, U},   {"running", Disable, R},
      {"running", Reset, R},     {"running", Estop, S},    {"running", EstopFlag, S},
      {"running", InputOpen, S}, {"running", Silence, S},  {"running", Overcurrent, S}};
  for (const Row& r : table) {
    Bench b;
    b.hello();
    const std::string from = r.from;
    if (from != "safe") b.reset();
    if (from == "running") b.command(true, 10000);
    b.wait(1000);
    switch (r.ev) {
      case Enable:
        b.command(true, 10000);
        break;
      case Disable:
        b.command(false);
        break;
      case Reset:
        b.reset();
        break;
      case Estop:
        b.host(proto::kEstop);
        break;
      case EstopFlag:
        b.command(true, 10000, proto::kCmdEstop);
        break;
      case InputOpen:
        b.hw.setEstopOpen(true);
        b.command(true, 10000);
        b.wait(1000);
        break;
      case Silence:
        b.wait(60000);
        break;
      case Overcurrent:
        b.hw.setCurrent(2, 4500);
        b.command(true, 10000);
        b.wait(1000);
        break;
    }
    EXPECT_EQ(b.core.state(), r.to) << r.from << " event " << r.ev;
    const bool driving = b.core.state() == U;
    for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(b.level(ch) != 0, driving) << r.from << " " << r.ev;
  }
}

TEST(FirmwareCore, HostSilenceZeroesThePwmWithin50msLatched) {
  Bench b;
  b.run(16384);
  EXPECT_EQ(b.level(), 400);
  const std::uint32_t last_command = b.now;
  // The host goes silent: the outputs hold until the silence reaches 50 ms, then zero.
  std::uint32_t zero_at = 0;
  for (int k = 0; k < 700 && !zero_at; ++k) {
    b.wait(100);
    if (b.level() == 0) zero_at = b.now;
  }
  ASSERT_NE(zero_at, 0u);
  EXPECT_LE(zero_at - last_command, 50000u);
  EXPECT_GT(zero_at - last_command, 49000u);
  EXPECT_TRUE(b.core.faults() & proto::kFaultHostTimeout);
  EXPECT_EQ(b.last().state, proto::kStateSafe);
  EXPECT_TRUE(b.last().faults & proto::kFaultHostTimeout);
  // Latched: an enabled command alone does not restart the drives, a reset then one does.
  b.command(true, 16384);
  EXPECT_EQ(b.level(), 0);
  b.reset();
  EXPECT_EQ(b.level(), 0);  // a reset never starts them by itself
  b.command(true, 16384);
  EXPECT_EQ(b.level(), 400);
  // Commands every 40 ms keep it running indefinitely.
  for (int k = 0; k < 20; ++k) {
    b.wait(40000);
    b.command(true, 16384);
  }
  EXPECT_EQ(b.level(), 400);
  EXPECT_EQ(b.core.state(), proto::kStateRunning);
}

/// The silence stop does not depend on the host's hello: a host that resets and enables the
/// outputs without one, then dies, still has them zeroed within 50 ms; and hellos alone do not
/// keep running outputs alive.
TEST(FirmwareCore, HostSilenceStopsOutputsEnabledWithoutAHelloAndHellosDoNotFeedIt) {
  for (const bool hellos : {false, true}) {
    Bench b;
    b.reset();
    b.command(true, 16384);
    ASSERT_EQ(b.level(), 400) << "hellos " << hellos;
    EXPECT_FALSE(b.core.streaming());
    const std::uint32_t last_command = b.now;
    std::uint32_t zero_at = 0;
    for (int k = 0; k < 700 && !zero_at; ++k) {
      b.wait(100);
      if (hellos && k % 50 == 0) b.hello();  // every 5 ms
      if (b.level() == 0) zero_at = b.now;
    }
    ASSERT_NE(zero_at, 0u) << "hellos " << hellos;
    EXPECT_LE(zero_at - last_command, 50000u) << "hellos " << hellos;
    EXPECT_GT(zero_at - last_command, 49000u) << "hellos " << hellos;
    EXPECT_TRUE(b.core.faults() & proto::kFaultHostTimeout);
  }
}

TEST(FirmwareCore, EmergencyStopInputLatchesUntilClosedAndReset) {
  Bench b;
  b.run(-8000);
  EXPECT_LT(b.level(), 0);
  b.hw.setEstopOpen(true);
  b.wait(1000);
  EXPECT_EQ(b.level(), 0);
  EXPECT_TRUE(b.last().inputs & proto::kInputEstopOpen);
  EXPECT_TRUE(b.last().faults & proto::kFaultEstopInput);
  // A reset while the circuit is still open keeps the fault.
  b.reset();
  b.command(true, -8000);
  EXPECT_EQ(b.core.state(), proto::kStateSafe);
  EXPECT_EQ(b.level(), 0);
  // Closed again: still latched until the reset.
  b.hw.setEstopOpen(false);
  b.wait(1000);
  b.command(true, -8000);
  EXPECT_EQ(b.level(), 0);
  b.reset();
  b.command(true, -8000);
  EXPECT_EQ(b.core.state(), proto::kStateRunning);
  EXPECT_EQ(b.level(), -195);  // round(-8000 * 799 / 32767)
  // The host's stop, by message or by flag, latches the same way.
  b.host(proto::kEstop);
  EXPECT_EQ(b.level(), 0);
  EXPECT_TRUE(b.core.faults() & proto::kFaultEstopCommand);
  b.reset();
  b.command(true, 1000, proto::kCmdEstop);
  EXPECT_EQ(b.level(), 0);
  EXPECT_EQ(b.core.state(), proto::kStateSafe);
}

TEST(FirmwareCore, CurrentLimitTripsAfter20msOrAtOnceAboveTwice) {
  Bench b;
  b.run(20000);
  // 2.1 A on channel 3 for 19 ms: no trip.
  b.hw.setCurrent(3, 2100);
  for (int k = 0; k < 19; ++k) {
    b.wait(1000);
    b.command(true, 20000);
  }
  EXPECT_EQ(b.core.state(), proto::kStateRunning);
  // Back under the limit resets the count; then 20 ms over trips.
  b.hw.setCurrent(3, 1900);
  b.wait(1000);
  b.hw.setCurrent(3, -2100);
  int ticks = 0;
  while (b.core.state() == proto::kStateRunning && ticks < 50) {
    b.wait(1000);
    b.command(true, 20000);
    ++ticks;
  }
  EXPECT_EQ(ticks, 20);
  EXPECT_EQ(b.core.overcurrentMask(), 1u << 3);
  EXPECT_TRUE(b.last().faults & proto::kFaultOvercurrent);
  EXPECT_EQ(b.last().overcurrent, 1u << 3);
  for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(b.level(ch), 0);
  // A reset while the current is still high keeps the fault; once it has fallen it clears.
  b.reset();
  EXPECT_EQ(b.core.state(), proto::kStateSafe);
  b.hw.setCurrent(3, 0);
  b.wait(1000);
  b.reset();
  EXPECT_EQ(b.core.state(), proto::kStateReady);
  EXPECT_EQ(b.core.overcurrentMask(), 0u);
  // Above twice the limit: the next tick trips.
  b.command(true, 20000);
  b.hw.setCurrent(0, 4001);
  b.wait(1000);
  EXPECT_EQ(b.core.state(), proto::kStateSafe);
  EXPECT_EQ(b.core.overcurrentMask(), 1u);
}

TEST(FirmwareCore, CountsGeneratedQuadratureSequences) {
  Bench b;
  std::mt19937 rng(7);
  // Encoders anywhere at power-up: the board counts from 0 there.
  std::int64_t start[6], pos[6];
  for (int ch = 0; ch < 6; ++ch) {
    start[ch] = pos[ch] = static_cast<std::int64_t>(rng() % 1000) - 500;
    b.hw.placeEncoder(static_cast<std::uint8_t>(ch), pos[ch]);
  }
  b.hello();
  std::uniform_int_distribution<int> step(-40, 40);
  long edges = 0;
  for (int k = 0; k < 500; ++k) {
    for (int ch = 0; ch < 6; ++ch) {
      pos[ch] += step(rng) * (ch + 1);
      edges += b.hw.moveEncoder(static_cast<std::uint8_t>(ch), pos[ch]);
    }
    b.wait(1000, 1000);
    for (int ch = 0; ch < 6; ++ch) ASSERT_EQ(b.last().counts[ch], pos[ch] - start[ch]) << k;
  }
  EXPECT_GT(edges, 100000);
  EXPECT_FALSE(b.core.faults() & proto::kFaultEncoder);
  // The x4 table, both directions, every state.
  EXPECT_EQ(Encoders::step(0, 1), 1);
  EXPECT_EQ(Encoders::step(1, 3), 1);
  EXPECT_EQ(Encoders::step(3, 2), 1);
  EXPECT_EQ(Encoders::step(2, 0), 1);
  EXPECT_EQ(Encoders::step(1, 0), -1);
  EXPECT_EQ(Encoders::step(3, 1), -1);
  EXPECT_EQ(Encoders::step(2, 3), -1);
  EXPECT_EQ(Encoders::step(0, 2), -1);
  for (int s = 0; s < 4; ++s)
    EXPECT_EQ(Encoders::step(static_cast<std::uint8_t>(s), static_cast<std::uint8_t>(s)), 0);
  // A glitch (both lines at once) is flagged and does not count; the drives stay on.
  b.reset();
  b.command(true, 5000);
  const std::int32_t before = b.last().counts[2];
  const std::uint8_t ab = b.hw.encoders().state(2);
  b.hw.glitchEncoder(2, static_cast<std::uint8_t>(ab ^ 3u));
  b.wait(1000, 1000);
  EXPECT_EQ(b.last().counts[2], before);
  EXPECT_TRUE(b.last().faults & proto::kFaultEncoder);
  EXPECT_EQ(b.core.state(), proto::kStateRunning);
  // A reset may zero the counts.
  b.reset(proto::kResetFaults | proto::kResetCounts);
  b.wait(1000, 1000);
  for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(b.last().counts[ch], 0);
}

TEST(FirmwareCore, DutiesToPwmLevels) {
  struct Case {
    std::int16_t duty;
    int level;
  };
  // level = round(duty * 799 / 32767), halves away from zero.
  for (const Case c :
       {Case{32767, 799}, Case{-32767, -799}, Case{16384, 400}, Case{0, 0}, Case{20, 0},
        Case{21, 1}, Case{-21, -1}, Case{8192, 200}, Case{-24576, -599}}) {
    Bench b;
    b.run(c.duty);
    EXPECT_EQ(b.level(), c.level) << c.duty;
  }
  // Each channel its own duty, the status echoing the command's sequence number.
  Bench b;
  b.hello();
  b.reset();
  proto::Command c{};
  c.flags = proto::kCmdEnable;
  const std::int16_t d[6] = {32767, -32767, 0, 100, -100, 20000};
  for (int i = 0; i < 6; ++i) c.duty[i] = d[i];
  std::uint8_t body[proto::kMaxBody];
  const std::uint8_t my_seq = b.seq;
  b.host(proto::kCommand, body, proto::packCommand(c, body));
  b.wait(1000, 1000);
  const int want[6] = {799, -799, 0, 2, -2, 488};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(b.level(i), want[i]) << i;
  EXPECT_EQ(b.last().ack_seq, my_seq);
  EXPECT_EQ(b.last().state, proto::kStateRunning);
}

TEST(FirmwareCore, GarbageFromTheHostIsCountedAndSkipped) {
  Bench b;
  b.run(10000);
  for (std::uint8_t x : Bytes{0x55, 0x12, 0x00, 0x99, 0x98, 0x00}) b.hw.pushRx(x);
  b.command(true, 20000);
  b.wait(1000, 1000);
  EXPECT_EQ(b.level(), 488);
  EXPECT_EQ(b.last().rx_errors, 2);
  EXPECT_EQ(b.core.state(), proto::kStateRunning);
}

TEST(FirmwareCore, FramesEncodedIntoTheRingAreTheCodecsBytes) {
  // The core writes frames straight into its ring (one pass); the bytes are encodeFrame's.
  Bench b;
  std::vector<std::uint8_t> sent;
  b.core.boot(defaultBoardConfig(), 0, false);
  TickInputs in{};
  in.now_us = 100000;
  for (int i = 0; i < 6; ++i)
    in.counts[i] = (i - 2) * 70000, in.current_ma[i] = static_cast<std::int16_t>(-300 * i);
  b.core.tick(in);  // a heartbeat, seq 0
  std::uint8_t x;
  while (b.core.txPop(x)) sent.push_back(x);
  proto::Heartbeat h{100000, proto::kStateSafe, proto::kFaultPowerOn};
  std::uint8_t body[proto::kMaxBody], w[proto::kMaxWire];
  size_t k = proto::encodeFrame(proto::kHeartbeat, 0, body, proto::packHeartbeat(h, body), w);
  EXPECT_EQ(sent, Bytes(w, w + k));
  // Hello: the hello answer (seq 1) and the status of that sample (seq 2).
  const size_t hk = proto::encodeFrame(proto::kHello, 0, nullptr, 0, w);
  for (size_t i = 0; i < hk; ++i) b.core.receive(w[i], 100000);
  sent.clear();
  while (b.core.txPop(x)) sent.push_back(x);
  proto::HelloAck a{1, kFirmwareMajor, kFirmwareMinor, 6, 799, 1000, 50, 2000};
  Bytes want;
  k = proto::encodeFrame(proto::kHelloAck, 1, body, proto::packHelloAck(a, body), w);
  want.insert(want.end(), w, w + k);
  proto::Status s{};
  s.time_us = 100000;
  s.state = proto::kStateSafe;
  s.faults = proto::kFaultPowerOn;
  for (int i = 0; i < 6; ++i) s.counts[i] = in.counts[i], s.current_ma[i] = in.current_ma[i];
  k = proto::encodeFrame(proto::kStatus, 2, body, proto::packStatus(s, body), w);
  want.insert(want.end(), w, w + k);
  EXPECT_EQ(sent, want);
}

TEST(FirmwareCore, FullTransmitBufferDropsWholeFrames) {
  BoardCore core;
  core.boot(defaultBoardConfig(), 0, false);
  SimHardware hw;
  std::uint8_t w[proto::kMaxWire];
  const size_t k = proto::encodeFrame(proto::kHello, 0, nullptr, 0, w);
  for (size_t i = 0; i < k; ++i) core.receive(w[i], 0);
  // Nobody drains the ring: ticks pile up statuses until no whole one fits.
  for (std::uint32_t t = 1000; t <= 20000; t += 1000) {
    TickInputs in{};
    in.now_us = t;
    core.tick(in);
  }
  EXPECT_GT(core.txDropped(), 0u);
  proto::Receiver rx;
  std::uint8_t b;
  while (core.txPop(b)) rx.push(b);
  EXPECT_EQ(rx.counters().errors, 0u);  // never a part of a frame
  EXPECT_GE(rx.counters().frames, 4u);
  (void)hw;
}

}  // namespace
