// Session::cycle never touches the heap: on the Runner's plant (joint and tunnel controllers, as
// `cablekit simulate` runs them) and on the simulated device with the tension clamp. This
// executable links the library as built and counts every allocation
// (counting_malloc.hpp): operator new's and Eigen's.
#include <gtest/gtest.h>

#include <vector>

#include "../canopen_rig.hpp"
#include "cablekit/control/controller.hpp"
#include "cablekit/device/canopen.hpp"
#include "cablekit/device/canopen_slave.hpp"
#include "cablekit/device/cia402.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/session/backend.hpp"
#include "cablekit/session/runner_backend.hpp"
#include "cablekit/session/session.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "counting_malloc.hpp"

using namespace cablekit;

namespace {

/// Runs `cycles` session cycles; the number of allocations they made.
long allocationsOver(Session& s, int cycles) {
  int ok = 0;
  const long before = g_mallocs.load();
  for (int k = 0; k < cycles; ++k) ok += s.cycle() == SessionStatus::Ok;
  const long n = g_mallocs.load() - before;
  EXPECT_EQ(ok, cycles);
  return n;
}

/// Records the tunnel's field magnitude as an extra column, as cablekit simulate's hooks do.
class FieldHooks final : public SessionHooks {
 public:
  void observe(const Session& s, Pose& reference, std::span<double> extra) noexcept override {
    reference = s.controller().pose();
    if (!extra.empty()) extra[0] = s.controller().tensions().sum();
  }
};

}  // namespace

TEST(SessionNoHeap, CycleOnTheRunnersPlantWithJointAndTunnelControllers) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap drives(m);
  const Trajectory ex = loadTrajectory("polygon_sophia3");
  TrajectoryState s0;
  ex.evaluate(ex.startTime(), s0);
  for (ControllerType type : {ControllerType::Joint, ControllerType::Tunnel}) {
    ControllerSpec spec;
    spec.type = type;
    auto c = makeController(m, drives, spec);
    ControllerGoal g;
    if (type == ControllerType::Joint) {
      g.kind = ControllerGoal::Kind::Trajectory;
      g.trajectory = &ex;
    } else {
      g.kind = ControllerGoal::Kind::Target;
      g.target = ex.poses().col(2);
    }
    c->setGoal(g, 0.0);
    SimulatorOptions so;
    so.cable_damping_time = 4e-2;
    so.viscous_friction = 1e-4;
    Simulator sim(m, so);
    sim.reset(s0.pose, c->start(s0.pose), m.homeBlocks());
    HandOptions hand;
    hand.type = HandOptions::Type::SpringDamper;
    hand.target = s0.pose;
    FollowingHand subject(ex, 300.0, 10.0, ex.duration());
    RunnerBackend backend(sim, RunOptions{}, SensorOptions{}, hand, &subject);
    SessionOptions o;
    o.duration = 0.5;
    o.limits = TensionLimitMode::None;
    o.extra_columns = {"sum_f"};
    FieldHooks hooks;
    Session s(m, drives, backend, *c, o, &hooks);
    s.cycle();  // first-cycle set-up inside the controller
    EXPECT_EQ(allocationsOver(s, 300), 0) << toString(type);
    EXPECT_EQ(s.record().rows(), 301);
  }
}

TEST(SessionNoHeap, TheCounterSeesOperatorNewAndEigen) {
  const long before = g_mallocs.load();
  {
    std::vector<int> v(100);
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(30, 30);
    EXPECT_EQ(v.size() + static_cast<size_t>(m.size()), 1000u);
  }
  EXPECT_GE(g_mallocs.load() - before, 2);
}

TEST(SessionNoHeap, CycleOnTheSimulatedDeviceWithTheTensionClamp) {
  const RobotModel m = loadRobot("cube2");
  const DriveMap drives(m);
  const Trajectory ex = loadTrajectory("cube2_shoulder_flexion");
  TrajectoryState s0;
  ex.evaluate(ex.startTime(), s0);
  ControllerSpec spec;
  spec.drive = DriveMode::Voltage;
  auto c = makeController(m, drives, spec);
  ControllerGoal g;
  g.kind = ControllerGoal::Kind::Trajectory;
  g.trajectory = &ex;
  c->setGoal(g, 0.0);
  SimulatedBackendOptions bo;
  bo.simulator.dc_motor = spec.dc_motor;
  SimulatedBackend backend(m, bo, s0.pose, c->start(s0.pose));
  SessionOptions o;
  o.duration = 0.5;
  Session s(m, drives, backend, *c, o);
  s.cycle();
  EXPECT_EQ(allocationsOver(s, 300), 0);
  EXPECT_EQ(s.counters().cycles, 301);
}

// The CANopen cyclic exchange (docs/drives.md): the master's process, update and SYNC with its
// RPDOs, the bus, the simulated drives' SYNC, TPDOs and heartbeats, for Sophia-3's four drives.
TEST(SessionNoHeap, CanopenCyclicExchangeOverTheVirtualBus) {
  test::FourDriveRig rig(Cia402Mode::Homing);
  ASSERT_TRUE(rig.enable());
  auto& drives = rig.drives;
  const long before = g_mallocs.load();
  for (int c = 0; c < 500; ++c) {
    drives[0].setTargets(static_cast<std::int16_t>(c % 300), 0);
    drives[2].setTargets(0, c);
    rig.cycle();
  }
  EXPECT_EQ(g_mallocs.load() - before, 0);
  EXPECT_EQ(drives[2].positionActual(), 498);
}

TEST(SessionNoHeap, CanopenBackendReadWriteAdvance) {
  test::CanopenBackendRig rig;
  for (int c = 0; c < 50; ++c) rig.cycle();  // enabled, the first set-points held
  ASSERT_EQ(rig.backend->driveState(0), Cia402State::OperationEnabled);
  const long before = g_mallocs.load();
  for (int c = 0; c < 500; ++c) rig.cycle();
  EXPECT_EQ(g_mallocs.load() - before, 0);
  EXPECT_TRUE(rig.sample.fresh[0]);
}
