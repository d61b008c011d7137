// The master and four simulated drives on one virtual bus (Sophia-3's nodes 10, 20, 30, 40 of
// thesis 5.2): start-up over SDO, the cyclic exchange, and the transport's faults.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "cablekit/device/canopen.hpp"
#include "cablekit/device/canopen_slave.hpp"
#include "cablekit/device/cia402.hpp"

using namespace cablekit;

namespace {

/// Sophia-3's network: motors 1-2 in cyclic torque, motor 3 in cyclic position, the screw
/// (motor 0) in homing. One control cycle is 1 ms = two bus ticks (request, answer).
struct Network {
  static constexpr int kIds[4] = {10, 20, 30, 40};
  static constexpr Cia402Mode kModes[4] = {
      Cia402Mode::CyclicSynchronousTorque, Cia402Mode::CyclicSynchronousTorque,
      Cia402Mode::CyclicSynchronousPosition, Cia402Mode::Homing};
  static constexpr std::uint16_t kHeartbeatMs = 20;
  VirtualCanBus bus;
  VirtualCanPort& master_port = bus.attach();
  CanopenMaster master{master_port, CanopenMasterOptions{}};
  std::vector<std::unique_ptr<IdealSlaveMotor>> motors;
  std::vector<std::unique_ptr<SimulatedCia402Drive>> slaves;
  std::vector<Cia402Drive> drives;
  std::vector<VirtualCanPort*> ports;
  Micros now = 0;
  /// Method 17, home offset 0, 40000 increments/s to the switch, 1000 off it.
  HomingParameters homing{17, 0, 40000, 1000, 100000};

  Network() {
    for (int k = 0; k < 4; ++k) {
      ports.push_back(&bus.attach());
      motors.push_back(std::make_unique<IdealSlaveMotor>(-5000, 5000, 1000));
      slaves.push_back(std::make_unique<SimulatedCia402Drive>(
          *ports.back(), SimulatedDriveOptions{kIds[k]}, *motors.back()));
      const int slot = master.addNode(cia402NodeConfig(kIds[k], kModes[k], kHeartbeatMs));
      drives.emplace_back(master, slot);
    }
    for (auto& s : slaves) s->powerOn(0);
  }
  /// One control cycle: master reads, drives update, SYNC; the bus carries it; the slaves
  /// answer; the bus carries that.
  void cycle() {
    master.process(now);
    for (auto& d : drives) d.update();
    master.sync(now);
    bus.tick();
    for (auto& s : slaves) s->step(now);
    bus.tick();
    now += 1000;
  }
  /// Start-up: configuration over SDO, NMT start, operation enabled. False when it did not
  /// finish within the cycles.
  bool start(int cycles = 2000) {
    for (int k = 0; k < 4; ++k) queueCia402Setup(master, k, kModes[k], homing);
    int n = 0;
    auto idle = [&] {
      for (int k = 0; k < 4; ++k) {
        if (master.sdoState(k) != SdoQueueState::Idle) return false;
      }
      return true;
    };
    while (!idle() && n++ < cycles) cycle();
    if (!idle()) return false;
    master.nmt(NmtCommand::Start, 0);
    for (auto& d : drives) d.request(Cia402State::OperationEnabled);
    while (n++ < cycles) {
      cycle();
      bool all = true;
      for (auto& d : drives) all = all && d.state() == Cia402State::OperationEnabled;
      if (all) return true;
    }
    return false;
  }
};

}  // namespace

TEST(CanopenSystem, Sophia3sFourDrivesStartAndFollowTheirCommands) {
  Network net;
  ASSERT_TRUE(net.start());
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(net.master.sdoState(k), SdoQueueState::Idle) << toString(net.master.sdoFailure(k));
    EXPECT_EQ(net.master.nmtState(k), NmtState::Operational);
    EXPECT_EQ(net.drives[static_cast<size_t>(k)].modeDisplay(),
              static_cast<std::int8_t>(Network::kModes[k]));
  }
  EXPECT_LT(net.now, 400'000) << "start-up took " << net.now << " us";
  net.drives[0].setTargets(300, 0);
  net.drives[1].setTargets(-200, 0);
  net.drives[2].setTargets(0, -1234);
  for (int c = 0; c < 5; ++c) net.cycle();
  EXPECT_EQ(net.drives[0].torqueActual(), 300);
  EXPECT_EQ(net.drives[1].torqueActual(), -200);
  EXPECT_EQ(net.drives[2].positionActual(), -1234);
  EXPECT_TRUE(net.drives[0].fresh());
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(net.master.lost(k));
  EXPECT_EQ(net.bus.lost(), 0);
}

TEST(CanopenSystem, TheScrewHomesThroughTheMaster) {
  Network net;
  ASSERT_TRUE(net.start());
  Cia402Drive& screw = net.drives[3];
  EXPECT_EQ(screw.statusword() & 0x3400, 0x0400);
  screw.setModeBits(controlword::kHomingStart);
  int c = 0;
  while (c++ < 1000 && (screw.statusword() & statusword::kHomingAttained) == 0) net.cycle();
  EXPECT_EQ(screw.statusword() & 0x3400, 0x1400);
  EXPECT_NEAR(screw.positionActual(), 0, 2) << "home offset 0 at the switch";
  EXPECT_NEAR(net.motors[3]->position(), -5000, 2);
}

TEST(CanopenSystem, ASilentNodeIsLostWithinThreeHeartbeatPeriods) {
  const Micros period = Network::kHeartbeatMs * 1000;
  for (Micros phase : {0, 3000, 7000, 13000, 19000}) {
    Network net;
    ASSERT_TRUE(net.start());
    for (int c = 0; c < phase / 1000; ++c) net.cycle();
    const Micros silenced = net.now;
    net.ports[1]->setSilent(true);
    while (!net.master.lost(1) && net.now < silenced + 10 * period) net.cycle();
    ASSERT_TRUE(net.master.lost(1));
    EXPECT_LE(net.master.lostAt(1) - silenced, 3 * period) << "phase " << phase;
    EXPECT_FALSE(net.master.lost(0));
    EXPECT_FALSE(net.drives[1].fresh()) << "its TPDOs stop too";
    // Heard again: found, its state known.
    net.ports[1]->setSilent(false);
    for (int c = 0; c < 2 * Network::kHeartbeatMs; ++c) net.cycle();
    EXPECT_FALSE(net.master.lost(1));
  }
}

TEST(CanopenSystem, BusOffLosesEveryNodeAndAFrameLossBurstOnlyStaleSamples) {
  const Micros period = Network::kHeartbeatMs * 1000;
  {
    Network net;
    ASSERT_TRUE(net.start());
    net.bus.faults().drop_next = 12;  // a burst: a few cycles' PDOs
    int stale = 0;
    for (int c = 0; c < 10; ++c) {
      net.cycle();
      stale += !net.drives[0].fresh();
    }
    EXPECT_GT(stale, 0);
    EXPECT_LT(stale, 10);
    for (int k = 0; k < 4; ++k) EXPECT_FALSE(net.master.lost(k)) << "a burst is not a lost node";
    net.cycle();
    EXPECT_TRUE(net.drives[0].fresh());
  }
  {
    Network net;
    ASSERT_TRUE(net.start());
    net.master_port.setBusOff(true);
    const Micros off = net.now;
    EXPECT_EQ(net.master.sync(net.now + 1000), CanStatus::BusOff);
    while (net.now < off + 4 * period) net.cycle();
    for (int k = 0; k < 4; ++k) {
      EXPECT_TRUE(net.master.lost(k));
      EXPECT_LE(net.master.lostAt(k) - off, 3 * period);
    }
  }
}

TEST(CanopenSystem, ACorruptedPdoIsCountedAndADelayedBusLeavesStaleSamples) {
  Network net;
  ASSERT_TRUE(net.start());
  net.bus.faults().corrupt_id = cob::tpdo(1, 20);
  net.bus.faults().corrupt_dlc = 3;
  for (int c = 0; c < 5; ++c) net.cycle();
  EXPECT_GE(net.master.pdoLengthErrors(1), 4);
  EXPECT_FALSE(net.drives[1].fresh());
  EXPECT_TRUE(net.drives[0].fresh());
  net.bus.faults().corrupt_id = -1;
  net.bus.faults().extra_delay_ticks = 2;  // the answers come a cycle late
  net.cycle();
  net.cycle();
  EXPECT_FALSE(net.drives[0].fresh());
}

TEST(CanopenSystem, ADriveFaultArrivesAsEmcyAndIsResetByTheMaster) {
  Network net;
  ASSERT_TRUE(net.start());
  net.slaves[0]->setFault(0x2310, true);
  net.cycle();
  net.cycle();
  EmcyMessage m;
  ASSERT_TRUE(net.master.popEmergency(m));
  EXPECT_EQ(m.node, 10);
  EXPECT_EQ(m.code, 0x2310);
  EXPECT_EQ(net.drives[0].state(), Cia402State::Fault);
  for (int c = 0; c < 10; ++c) net.cycle();
  EXPECT_EQ(net.drives[0].state(), Cia402State::Fault) << "the cause is still there";
  net.slaves[0]->setFault(0x2310, false);
  for (int c = 0; c < 12; ++c) net.cycle();
  EXPECT_EQ(net.drives[0].state(), Cia402State::OperationEnabled);
  ASSERT_TRUE(net.master.popEmergency(m));
  EXPECT_EQ(m.code, 0x0000) << "error reset";
}

TEST(CanopenSystem, AnSdoToASilentNodeTimesOutAndAnUnsupportedModeIsNamed) {
  Network net;
  net.ports[2]->setSilent(true);
  ASSERT_TRUE(net.master.sdoRead(2, 0x1000, 0));
  for (int c = 0; c < 30; ++c) net.cycle();
  ASSERT_EQ(net.master.sdoState(2), SdoQueueState::Failed);
  EXPECT_EQ(net.master.sdoFailure(2).code, SdoAbort::ProtocolTimedOut);
  net.ports[2]->setSilent(false);
  net.master.clearSdo(2);
  net.master.sdoWrite(2, od::kModesOfOperation, 0, 1, 1);  // profile position: not supported
  for (int c = 0; c < 5; ++c) net.cycle();
  ASSERT_EQ(net.master.sdoState(2), SdoQueueState::Failed);
  EXPECT_EQ(toString(net.master.sdoFailure(2)),
            "node 30: SDO download 0x6060:00 aborted by the server: invalid value for parameter "
            "(0x06090030)");
}
