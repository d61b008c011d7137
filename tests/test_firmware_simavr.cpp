// CUBE^2's board firmware as built for the ATmega2560 (firmware/cube2_board/avr/), run in simavr
// (firmware/cube2_board/simavr/avr_board.hpp) with its UART0 on a pseudo-terminal that the
// host's SerialBackend talks to: heartbeats before the hello, the handshake and version, a status
// every millisecond, commanded duties in the PWM registers, quadrature edges on the encoder pins
// counted, the e-stop input, and host silence zeroing every PWM output within 50 ms of simulated
// time. Skipped, saying why, only when simavr or avr-g++ was not found at configure time.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <vector>

#include "cablekit/device/serial_backend.hpp"
#include "cablekit/model/load.hpp"
#include "cube2_protocol.hpp"
#if CABLEKIT_HAVE_SIMAVR
#include "avr_board.hpp"
#endif

namespace {

using namespace cablekit;

#if CABLEKIT_HAVE_SIMAVR

/// The AVR's time passes in the backend's advance(): one millisecond per control period.
struct AvrClock final : SerialBoardClock {
  cube2::AvrBoard& avr;
  explicit AvrClock(cube2::AvrBoard& a) : avr(a) {}
  std::uint64_t step(std::uint64_t host_bytes, bool pass_period) noexcept override {
    const std::uint64_t before = avr.bytesSent();
    avr.runUntilReceived(host_bytes, 5000);
    avr.run(pass_period ? 1000 : 2000);
    return avr.bytesSent() - before;
  }
};

struct AvrRig {
  cube2::AvrBoard avr{CUBE2_BOARD_ELF};
  AvrClock clock{avr};
  RobotModel model = loadRobot("cube2");
  std::unique_ptr<SerialBackend> serial;
  SensorReadings r;
  void connect() {
    SerialBackendOptions o;
    o.path = avr.ptyName();
    o.clock = &clock;
    o.motor.bridge_drop = 2.0;
    serial = std::make_unique<SerialBackend>(model, o);
  }
  BackendStatus cycle(const std::vector<double>& duty) {
    const BackendStatus s = serial->read(r);
    DriveCommand c;
    c.mode = DriveMode::Voltage;
    c.value.setZero(6);
    c.inhibit = duty.empty();
    for (size_t i = 0; i < duty.size(); ++i) c.value[static_cast<int>(i)] = duty[i];
    serial->write(c);
    serial->advance();
    return s;
  }
  bool allZero() const {
    for (int k = 0; k < 12; ++k)
      if (avr.ocr(k) != 0) return false;
    return true;
  }
};

TEST(FirmwareSimavr, HeartbeatsThenHandshakeAndVersion) {
  AvrRig rig;
  // Before any hello: a heartbeat every 100 ms, the board safe with its power-on fault.
  const int fd = ::open(rig.avr.ptyName().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  termios t{};
  tcgetattr(fd, &t);
  cfmakeraw(&t);
  tcsetattr(fd, TCSANOW, &t);
  rig.avr.run(350000);
  usleep(20000);
  cube2::proto::Receiver rx;
  std::vector<cube2::proto::Heartbeat> hb;
  std::uint8_t buf[1024];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0)
    for (ssize_t i = 0; i < n; ++i)
      if (rx.push(buf[i]) == cube2::proto::kRxFrame && rx.type() == cube2::proto::kHeartbeat) {
        cube2::proto::Heartbeat h{};
        cube2::proto::unpackHeartbeat(rx.body(), rx.bodyLength(), h);
        hb.push_back(h);
      }
  ::close(fd);
  ASSERT_GE(hb.size(), 3u);
  EXPECT_NEAR(1e-6 * (hb[2].time_us - hb[1].time_us), 0.1, 0.002);
  EXPECT_EQ(hb[0].state, cube2::proto::kStateSafe);
  EXPECT_EQ(hb[0].faults & cube2::proto::kFaultPowerOn, cube2::proto::kFaultPowerOn);
  EXPECT_EQ(rx.counters().errors, 0u);
  // The host's handshake: the board's protocol and limits.
  rig.connect();
  const SerialBoardInfo& b = rig.serial->board();
  EXPECT_EQ(b.protocol, cube2::proto::kProtocolVersion);
  EXPECT_EQ(b.fw_major, 1);
  EXPECT_EQ(b.fw_minor, 0);
  EXPECT_EQ(b.channels, 6);
  EXPECT_EQ(b.pwm_top, 799);
  EXPECT_EQ(b.tick_us, 1000);
  EXPECT_EQ(b.host_timeout_ms, 50);
  EXPECT_EQ(b.current_limit_ma, 2000);
  // The timers as the firmware set them: fast PWM, TOP = ICRn = 799, no prescaler.
  for (const std::uint16_t tccrb : {0x81, 0x91, 0xA1, 0x121}) EXPECT_EQ(rig.avr.reg8(tccrb), 0x19);
  for (const std::uint16_t icr : {0x86, 0x96, 0xA6, 0x126}) EXPECT_EQ(rig.avr.reg16(icr), 799);
}

TEST(FirmwareSimavr, DutiesReachThePwmRegistersAndStatusesFlow) {
  AvrRig rig;
  rig.connect();
  const std::vector<double> duty = {0.5, -0.5, 0.25, -0.25, 1.0, 0.0};
  for (int k = 0; k < 5; ++k) rig.cycle(duty);
  EXPECT_EQ(rig.serial->boardStatus().state, cube2::proto::kStateRunning);
  // IN1 (wind in) carries positive duties, IN2 negative ones: round(d * 32767) * 799 / 32767.
  const int in1[6] = {400, 0, 200, 0, 799, 0}, in2[6] = {0, 400, 0, 200, 0, 0};
  for (int ch = 0; ch < 6; ++ch) {
    EXPECT_EQ(rig.avr.ocr(2 * ch), in1[ch]) << ch;
    EXPECT_EQ(rig.avr.ocr(2 * ch + 1), in2[ch]) << ch;
  }
  // A status every millisecond of the AVR's time, none lost or broken.
  const std::uint64_t s0 = rig.serial->stats().statuses;
  const double t0 = rig.serial->boardStatus().time;
  for (int k = 0; k < 200; ++k) ASSERT_EQ(rig.cycle(duty), BackendStatus::Ok) << k;
  // (A period of the clock is 1 ms plus the time the command takes to cross the UART.)
  const double dt = rig.serial->boardStatus().time - t0;
  EXPECT_NEAR(dt, 0.200, 0.005);
  EXPECT_NEAR(static_cast<double>(rig.serial->stats().statuses - s0), 1e3 * dt, 2.0);
  EXPECT_EQ(rig.serial->stats().errors, 0u);
  EXPECT_EQ(rig.serial->stats().lost, 0u);
  // Inhibited: every output low at once (the status saying so comes a period later).
  rig.cycle({});
  EXPECT_TRUE(rig.allZero());
  rig.cycle({});
  EXPECT_EQ(rig.serial->boardStatus().state, cube2::proto::kStateReady);
}

TEST(FirmwareSimavr, EncoderEdgesAreCounted) {
  AvrRig rig;
  rig.connect();
  for (int k = 0; k < 3; ++k) rig.cycle({});
  const long long c4 = rig.r.encoder_counts[4];
  // From the pins' rest state 11 (pulled up): forward 11 -> 10 -> 00 -> 01 -> 11 (A, B), one
  // line at a time; 24 edges forward then 8 back, on channel 4 (A PB0, B PB1, PCINT0). Channels
  // 0..3 (port K, PCINT16..23) are not tested here: simavr 1.6 raises no pin-change interrupt
  // for port K of the ATmega2560 (the pins change, PCINT2 never fires); the host tests count
  // them through the same Encoders code.
  const int fwd[4][2] = {{1, 0}, {0, 0}, {0, 1}, {1, 1}};
  auto edge = [&](int s) {
    rig.avr.setPin('B', 0, fwd[s][0]);
    rig.avr.setPin('B', 1, fwd[s][1]);
    rig.avr.run(50);
  };
  for (int e = 0; e < 24; ++e) edge(e % 4);
  for (int e = 0; e < 8; ++e) edge((24 - 2 - e) % 4);  // the states backwards
  for (int k = 0; k < 3; ++k) rig.cycle({});
  EXPECT_EQ(rig.r.encoder_counts[4] - c4, 24 - 8);
  EXPECT_EQ(rig.r.encoder_counts[5], 0);
  EXPECT_EQ(rig.serial->boardStatus().faults & cube2::proto::kFaultEncoder, 0);
}

TEST(FirmwareSimavr, EstopInputStopsTheOutputs) {
  AvrRig rig;
  rig.connect();
  const std::vector<double> duty(6, 0.3);
  for (int k = 0; k < 5; ++k) rig.cycle(duty);
  ASSERT_FALSE(rig.allZero());
  rig.avr.setPin('C', 0, true);  // the normally-closed circuit opens
  rig.cycle(duty);
  EXPECT_TRUE(rig.allZero());  // the board's next tick
  rig.cycle(duty);
  rig.cycle(duty);  // the status of that tick read
  EXPECT_TRUE(rig.r.emergency_button);
  EXPECT_TRUE(rig.serial->boardStatus().faults & cube2::proto::kFaultEstopInput);
  EXPECT_EQ(rig.serial->boardStatus().state, cube2::proto::kStateSafe);
  rig.avr.setPin('C', 0, false);
  for (int k = 0; k < 3; ++k) rig.cycle({});
  for (int k = 0; k < 3; ++k) rig.cycle(duty);  // the enable edge resets the board
  EXPECT_FALSE(rig.allZero());
  EXPECT_FALSE(rig.r.emergency_button);
}

TEST(FirmwareSimavr, HostSilenceZeroesThePwmWithin50ms) {
  AvrRig rig;
  rig.connect();
  const std::vector<double> duty(6, 0.4);
  for (int k = 0; k < 10; ++k) rig.cycle(duty);
  ASSERT_FALSE(rig.allZero());
  // The last command has crossed the UART (the clock waits for its bytes): the host falls silent.
  const double t_last = rig.avr.time();
  double t_zero = -1.0;
  while (rig.avr.time() - t_last < 0.1) {
    rig.avr.run(100);
    if (rig.allZero()) {
      t_zero = rig.avr.time();
      break;
    }
  }
  ASSERT_GT(t_zero, 0.0) << "the outputs stayed on for 100 ms of silence";
  std::printf("[ simavr ] outputs zero %.2f ms after the last command\n", 1e3 * (t_zero - t_last));
  EXPECT_LE(t_zero - t_last, 0.050);
  EXPECT_GE(t_zero - t_last, 0.048);
  rig.avr.run(2000);
  rig.serial->read(rig.r);
  EXPECT_TRUE(rig.serial->boardStatus().faults & cube2::proto::kFaultHostTimeout);
  EXPECT_EQ(rig.serial->boardStatus().state, cube2::proto::kStateSafe);
  EXPECT_FALSE(rig.avr.crashed());
}

#else

TEST(FirmwareSimavr, SkippedWithoutSimavr) {
  GTEST_SKIP() << "simavr integration test skipped: " CABLEKIT_SIMAVR_MISSING
                  " (scripts/install-deps.sh installs gcc-avr avr-libc simavr libsimavr-dev)";
}

#endif

}  // namespace
