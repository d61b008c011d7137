// SerialBackend over a pseudo-terminal (include/cablekit/device/serial_backend.hpp): the
// handshake with the simulated CUBE^2 board, errors that name the port, duties reaching the
// board's PWM and counts coming back, the e-stop input as the emergency button, the reset that
// an enable sends, a silent board and a hung-up port within their bounds, and reconnection.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <cmath>
#include <string>

#include "cablekit/error.hpp"
#include "serial_rig.hpp"

namespace {

using namespace cablekit;

/// A plant at home and the simulated board in front of it, the backend on its pty.
struct Link {
  RobotModel model = loadRobot("cube2");
  RuntimeOptions ro = runtimeDefaults(model);
  SimulatedBackendOptions so = simulatedDeviceOptions(model, ro);
  std::unique_ptr<SimulatedBackend> plant;
  std::unique_ptr<SimulatedSerialBoard> board;
  std::unique_ptr<SerialBackend> serial;
  SensorReadings r;
  Link() {
    CableVector f;
    restTensions(model, model.home(), model.planeTilt(), model.device().limits.f_min,
                 model.device().limits.f_max, f);
    plant = std::make_unique<SimulatedBackend>(model, so, model.home(), f);
    board = std::make_unique<SimulatedSerialBoard>(model, *plant);
    serial = std::make_unique<SerialBackend>(model, options());
  }
  SerialBackendOptions options() const {
    SerialBackendOptions o;
    o.path = board->path();
    o.motor = ro.controller.dc_motor;
    o.clock = board.get();
    return o;
  }
  /// One cycle: read, write duty d on every channel (inhibit when nan), let a period pass.
  BackendStatus cycle(double d) {
    const BackendStatus s = serial->read(r);
    DriveCommand c;
    c.mode = DriveMode::Voltage;
    c.value.setConstant(model.numCables(), std::isnan(d) ? 0.0 : d);
    c.inhibit = std::isnan(d);
    serial->write(c);
    serial->advance();
    return s;
  }
};

TEST(SerialBackend, HandshakesWithTheSimulatedBoardOverAPty) {
  Link l;
  EXPECT_EQ(l.serial->linkState(), SerialLinkState::Up);
  const SerialBoardInfo& b = l.serial->board();
  EXPECT_EQ(b.protocol, 1);
  EXPECT_EQ(b.channels, 6);
  EXPECT_EQ(b.pwm_top, 799);
  EXPECT_EQ(b.tick_us, 1000);
  EXPECT_EQ(b.host_timeout_ms, 50);
  // The path is a link in a private temporary folder to the pty's slave, never a fixed name.
  EXPECT_EQ(l.board->path().rfind("/dev/", 0), std::string::npos);
  EXPECT_EQ(l.board->ptyName().rfind("/dev/pts/", 0), 0u);
  char target[256] = {};
  ASSERT_GT(readlink(l.board->path().c_str(), target, sizeof target - 1), 0);
  EXPECT_EQ(l.board->ptyName(), target);
  // The first read has the board's power-up sample; the board is safe (power-on fault).
  EXPECT_EQ(l.serial->read(l.r), BackendStatus::Ok);
  EXPECT_EQ(l.r.time, 0.0);
  EXPECT_EQ(l.r.fresh.count(), 6u);
  EXPECT_EQ(l.serial->boardStatus().state, 1);
  EXPECT_TRUE(l.serial->boardStatus().faults & 0x0001);
}

TEST(SerialBackend, ErrorsNameThePort) {
  const RobotModel m = loadRobot("cube2");
  SerialBackendOptions o;
  o.handshake_timeout = 0.3;
  o.path = "/nonexistent/ttyACM7";
  try {
    SerialBackend s(m, o);
    FAIL() << "opened " << o.path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("serial port /nonexistent/ttyACM7: cannot open it"),
              std::string::npos)
        << e.what();
  }
  o.path = "/dev/null";
  try {
    SerialBackend s(m, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("serial port /dev/null: not a serial port"),
              std::string::npos)
        << e.what();
  }
  // A pty with nobody behind it: no answer within the handshake time.
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  o.path = name;
  try {
    SerialBackend s(m, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(std::string("serial port ") + name +
                                         ": no answer from a CUBE^2 board within 0.3 s"),
              std::string::npos)
        << e.what();
  }
  close(master);
  close(slave);
  // Robots the board cannot drive.
  o.path = "/dev/null";
  EXPECT_THROW(SerialBackend(loadRobot("sophia3"), o), Error);  // blocks
}

TEST(SerialBackend, DutiesReachThePwmAndCountsComeBack) {
  Link l;
  // Inhibited: the board is told to stay off.
  for (int k = 0; k < 5; ++k) EXPECT_EQ(l.cycle(NAN), BackendStatus::Ok);
  EXPECT_EQ(l.board->state(), 1);  // still the power-on fault: nothing asked to clear it
  // Enabling sends a reset then the command: running with the duty's PWM level.
  const long long c0 = l.r.encoder_counts[0];
  for (int k = 0; k < 5; ++k) EXPECT_EQ(l.cycle(0.25), BackendStatus::Ok);
  EXPECT_EQ(l.board->state(), 3);
  for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(l.board->pwmLevel(ch), 200);  // 0.25 * 799
  EXPECT_EQ(l.serial->boardStatus().faults & 0x0001, 0);
  // 25 % winds every cable in: the counts fall (positive counts pay out), the currents flow.
  for (int k = 0; k < 100; ++k) l.cycle(0.25);
  EXPECT_LT(l.r.encoder_counts[0], c0 - 10);
  EXPECT_GT(l.r.motor_current[0], 0.0);
  EXPECT_NEAR(l.r.motor_torque[0], l.ro.controller.dc_motor.torque_constant * l.r.motor_current[0],
              1e-12);
  // The counts are the plant's (less its power-up value), the angle from them.
  SensorReadings p;
  l.plant->read(p);
  const CableVector a = l.r.motor_angle;
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(a[i], 2 * M_PI / 64 * static_cast<double>(l.r.encoder_counts[i]), 1e-12);
  EXPECT_NEAR(l.r.time, 0.109, 1e-9);  // read at the start of the 110th cycle
  EXPECT_EQ(l.serial->stats().errors, 0u);
  EXPECT_EQ(l.serial->stats().lost, 0u);
  // Inhibit again: zero at once.
  l.cycle(NAN);
  for (int ch = 0; ch < 6; ++ch) EXPECT_EQ(l.board->pwmLevel(ch), 0);
  EXPECT_EQ(l.board->state(), 2);
  EXPECT_EQ(l.board->maxDutyWhileStopped(), 0.0);
}

TEST(SerialBackend, EstopInputIsTheEmergencyButton) {
  Link l;
  for (int k = 0; k < 5; ++k) l.cycle(0.1);
  ASSERT_EQ(l.board->state(), 3);
  l.plant->pressEmergencyButton(true);
  l.cycle(0.1);
  l.cycle(0.1);
  EXPECT_TRUE(l.r.emergency_button);
  EXPECT_EQ(l.board->pwmLevel(0), 0);  // the board stopped by itself
  EXPECT_EQ(l.board->state(), 1);
  // Explained by the button: not a lost drive.
  EXPECT_EQ(l.cycle(0.1), BackendStatus::Ok);
  l.plant->pressEmergencyButton(false);
  l.cycle(NAN);
  l.cycle(NAN);
  EXPECT_FALSE(l.r.emergency_button);
  for (int k = 0; k < 3; ++k) l.cycle(0.1);  // the enable edge resets the board
  EXPECT_EQ(l.board->state(), 3);
}

TEST(SerialBackend, SilentBoardIsLostWithinTheLinkTimeout) {
  Link l;
  for (int k = 0; k < 10; ++k) ASSERT_EQ(l.cycle(0.1), BackendStatus::Ok);
  l.board->mute(true);
  int k = 0;
  while (l.cycle(0.1) == BackendStatus::Ok && k < 100) ++k;
  EXPECT_EQ(k, 20);  // 20 ms: link_timeout
  EXPECT_EQ(l.serial->linkState(), SerialLinkState::Silent);
  EXPECT_EQ(l.r.fresh.count(), 0u);  // and from the first silent cycle on, nothing fresh
  // The board still hears the host: the runtime's inhibit reaches it.
  l.cycle(NAN);
  EXPECT_EQ(l.board->pwmLevel(0), 0);
  l.board->mute(false);
  l.cycle(NAN);
  EXPECT_EQ(l.cycle(NAN), BackendStatus::Ok);
  EXPECT_EQ(l.serial->linkState(), SerialLinkState::Up);
  EXPECT_EQ(l.serial->stats().links_lost, 1u);
  EXPECT_EQ(l.serial->stats().reconnects, 1u);
}

TEST(SerialBackend, HungUpPortFailsAtOnceAndReconnects) {
  Link l;
  for (int k = 0; k < 10; ++k) ASSERT_EQ(l.cycle(0.1), BackendStatus::Ok);
  l.board->unplug();
  EXPECT_EQ(l.cycle(0.1), BackendStatus::Failed);  // the next read sees the hang-up
  EXPECT_EQ(l.serial->linkState(), SerialLinkState::Closed);
  // The board, unplugged, runs on: 50 ms without the host and its outputs are zero.
  int k = 0;
  while (l.board->pwmLevel(0) != 0 && k < 100) l.cycle(NAN), ++k;
  EXPECT_LE(k, 50);
  EXPECT_TRUE(l.board->faults() & 0x0002);
  // Plugged in again (a new pty behind the same path): reopened within reopen_interval.
  l.board->replug();
  k = 0;
  while (l.cycle(NAN) != BackendStatus::Ok && k < 1000) ++k;
  EXPECT_LE(k, 200 + 5);
  EXPECT_EQ(l.serial->linkState(), SerialLinkState::Up);
  EXPECT_EQ(l.board->boots(), 2);
  EXPECT_EQ(l.serial->stats().reconnects, 1u);
  for (int j = 0; j < 3; ++j) l.cycle(0.1);
  EXPECT_EQ(l.board->state(), 3);  // the enable edge cleared the new power-on fault
}

/// After a replug the runtime's clock goes on from where it was, one period a cycle: the
/// board's time does not restart behind it (the fault monitor's speeds and watchdog need it).
TEST(SerialBackend, TimeGoesOnAPeriodACycleAfterAReconnection) {
  Link l;
  for (int k = 0; k < 10; ++k) l.cycle(0.1);
  l.board->unplug();
  for (int k = 0; k < 300; ++k) l.cycle(NAN);  // 0.3 s out: the host's clock goes on
  const double before = l.r.time;
  EXPECT_NEAR(before, 0.31, 0.002);
  l.board->replug();
  int k = 0;
  while (l.cycle(NAN) != BackendStatus::Ok && k < 1000) ++k;
  ASSERT_EQ(l.serial->linkState(), SerialLinkState::Up);
  double last = l.r.time;
  EXPECT_GT(last, before);
  for (int j = 0; j < 20; ++j) {
    l.cycle(NAN);
    EXPECT_NEAR(l.r.time - last, 1e-3, 1e-6) << "cycle " << j << " after the reconnection";
    last = l.r.time;
  }
}

/// A board that restarts with the port left open (watchdog or brown-out) sends heartbeats: the
/// host says hello again and the link comes back without a replug; the counts go on from where
/// they were (the host's), not from the restarted board's zero.
TEST(SerialBackend, BoardRestartWithThePortOpenIsReconnected) {
  Link l;
  for (int k = 0; k < 50; ++k) ASSERT_EQ(l.cycle(0.3), BackendStatus::Ok);
  const long long count = l.r.encoder_counts[0];
  ASSERT_NE(count, 0);
  l.board->reboot();
  int k = 0;
  while (l.cycle(NAN) == BackendStatus::Ok && k < 100) ++k;  // lost: silent, then handshaking
  k = 0;
  while (l.cycle(NAN) != BackendStatus::Ok && k < 1000) ++k;
  EXPECT_EQ(l.serial->linkState(), SerialLinkState::Up);
  EXPECT_LE(k, 250);  // within a heartbeat period (100 ms) and the link timeout
  EXPECT_EQ(l.serial->stats().board_restarts, 1u);
  EXPECT_EQ(l.board->boots(), 2);
  // Inhibited since: the motor stood still, so the host's count is where it was.
  EXPECT_NEAR(static_cast<double>(l.r.encoder_counts[0]), static_cast<double>(count), 50.0);
  for (int j = 0; j < 3; ++j) l.cycle(0.1);
  EXPECT_EQ(l.board->state(), 3);  // the enable edge cleared the power-on fault
}

/// A port whose buffer is full (the board not reading) keeps only the newest command waiting:
/// the board, reading again, gets the latest duties, not a backlog of old ones.
TEST(SerialBackend, AFullPortKeepsOnlyTheNewestCommandWaiting) {
  Link l;
  for (int k = 0; k < 5; ++k) l.cycle(0.1);
  DriveCommand c;
  c.mode = DriveMode::Voltage;
  c.inhibit = false;
  int k = 0;
  for (; k < 200000 && l.serial->stats().tx_replaced < 10; ++k) {
    c.value.setConstant(l.model.numCables(), 0.1 + 1e-6 * k);
    l.serial->write(c);  // the board takes nothing until the next advance()
  }
  ASSERT_GE(l.serial->stats().tx_replaced, 10u) << "the port never filled in " << k << " writes";
  EXPECT_EQ(l.serial->stats().tx_dropped, 0u);
  // The board catches up; the next cycles carry 0.5: it runs at 0.5, not at a stale duty.
  for (int j = 0; j < 20; ++j) l.cycle(0.5);
  EXPECT_NEAR(l.board->duty(0), 0.5, 2.0 / l.board->pwmTop());
  EXPECT_EQ(l.serial->linkState(), SerialLinkState::Up);
}

TEST(SerialBackend, BoardFaultWhileEnabledIsADriveLost) {
  Link l;
  for (int k = 0; k < 5; ++k) l.cycle(0.1);
  ASSERT_EQ(l.board->state(), 3);
  l.serial->emergencyStop();  // as if someone else stopped the board
  l.serial->advance();
  EXPECT_EQ(l.cycle(0.1), BackendStatus::Failed);
  EXPECT_EQ(l.board->state(), 1);
  // Inhibit, then enable again: the reset clears it.
  l.cycle(NAN);
  l.cycle(0.1);
  EXPECT_EQ(l.cycle(0.1), BackendStatus::Ok);
  EXPECT_EQ(l.board->state(), 3);
}

}  // namespace
