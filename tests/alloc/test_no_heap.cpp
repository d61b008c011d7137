// Proves that inverse and forward kinematics and the wrench-closure test never touch the heap.
// This executable compiles the real-time sources itself with EIGEN_RUNTIME_NO_MALLOC and without
// NDEBUG, so an Eigen heap allocation inside the guarded region aborts there; malloc, counted
// (counting_malloc.hpp), catches every other allocation, operator new's included.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include "cablekit/cablekit.hpp"
#include "cablekit/device/runtime.hpp"
#include "cablekit/device/simulated_person.hpp"
#include "counting_malloc.hpp"

using namespace cablekit;

namespace {

/// Runs f with Eigen heap allocation forbidden and returns the number of allocations it made.
template <class F>
long countAllocations(F&& f) {
  const long before = g_mallocs.load();
  Eigen::internal::set_is_malloc_allowed(false);
  f();
  Eigen::internal::set_is_malloc_allowed(true);
  return g_mallocs.load() - before;
}

std::vector<std::string> robots() {
  std::vector<std::string> out = builtinRobotNames();
  for (const char* f : {"spatial8", "swivel8", "planar_mixed", "axis6", "point3"})
    out.push_back(std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/" + f + ".yaml");
  return out;
}

}  // namespace

TEST(NoHeap, GuardsCatchAllocations) {
  EXPECT_EQ(countAllocations([] {
              volatile double x = 1.0;
              (void)x;
            }),
            0);
  EXPECT_GE(countAllocations([] {
              std::vector<int> v(100);
              (void)v;
            }),
            1);
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd m(50, 50);
        m.setZero();
      },
      "");
}

TEST(NoHeap, InverseAndForwardKinematics) {
  for (const auto& name : robots()) {
    SCOPED_TRACE(name);
    const RobotModel r = loadRobot(name);
    KinematicsData d(r);
    ForwardWorkspace ws(r);
    ForwardResult res;
    res.pose = r.home();
    ForwardOptions warm, cold;
    cold.cold_start = true;
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Pose> poses;
    for (int t = 0; t < 50; ++t) {
      Pose x(r.dof());
      for (int k = 0; k < r.dof(); ++k)
        x[k] = r.workspaceMin()[k] + u(rng) * (r.workspaceMax()[k] - r.workspaceMin()[k]);
      poses.push_back(x);
    }
    const BlockVector s = r.homeBlocks();
    int ok = 0;
    volatile int closures = 0;
    const long n = countAllocations([&] {
      for (const Pose& x : poses) {
        if (inverseKinematics(r, x, s, d) != KinematicsStatus::Ok) continue;
        const CableVector l = d.length;
        forwardKinematics(r, l, s, x, warm, ws, res);
        forwardKinematics(r, l, s, r.home(), cold, ws, res);
        ok += res.status == ForwardStatus::Converged;
        closures = closures + wrenchClosure(d.A).closed() + crpmWrenchClosure(d.A).closed();
      }
    });
    EXPECT_EQ(n, 0);
    EXPECT_GT(ok, 0);
  }
}

TEST(NoHeap, InvoluteForwardKinematics) {
  const RobotModel r = loadRobot("sophia3");
  const auto [a, b] = involuteCablePair(r);
  ASSERT_GE(b, 0);
  KinematicsData d(r);
  ASSERT_EQ(inverseKinematics(r, r.home(), d), KinematicsStatus::Ok);
  ForwardResult res;
  res.pose = r.home();
  const CableVector l = d.length;
  const long n =
      countAllocations([&] { involuteForwardKinematics(r, l, a, b, InvoluteOptions{}, res); });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(res.status, ForwardStatus::Converged);
}

TEST(NoHeap, PerformanceIndices) {
  for (const char* name : {"cddr", "feriba3", "ennaiem", "sophia3"}) {
    SCOPED_TRACE(name);
    const RobotModel r = loadRobot(name);
    KinematicsData d(r);
    ASSERT_EQ(inverseKinematics(r, r.home(), d), KinematicsStatus::Ok);
    double dex = 0, inertial = 0, stiff = 0;
    PowerDissipation power;
    DofMatrix K;
    StiffnessOptions so;
    so.uniform_stiffness = 1000;
    const long n = countAllocations([&] {
      dexterity(r, d, DexterityOptions{}, dex);
      inertialIsotropy(r, d, InertiaOptions{}, inertial);
      stiffnessRatio(r, d, so, stiff);
      stiffnessMatrix(r, d, so, K);
      powerDissipation(r, d, PowerOptions{}, power);
    });
    EXPECT_EQ(n, 0);
    EXPECT_GT(dex, 0);
    EXPECT_GT(inertial, 0);
    EXPECT_GT(stiff, 0);
    EXPECT_GE(power.ratio, 1.0 - 1e-12);
  }
}

TEST(NoHeap, TensionDistribution) {
  for (const std::string& name : {std::string("ennaiem"), std::string("sophia3"),
                                  std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/spatial8.yaml"}) {
    SCOPED_TRACE(name);
    const RobotModel r = loadRobot(name);
    KinematicsData d(r);
    ASSERT_EQ(inverseKinematics(r, r.home(), d), KinematicsStatus::Ok);
    const int n = r.numCables(), m = r.dof();
    CableVector fmin(n), fmax(n);
    for (int i = 0; i < n; ++i) fmin[i] = r.cable(i).f_min, fmax[i] = r.cable(i).f_max;
    Wrench w = Wrench::Zero(m);
    w[0] = 1.0;
    const CableVector fref = 0.5 * (fmin + fmax);
    MinimumNormResult mn;
    TensionResult tr;
    NullSpaceResult ns;
    int ok = 0;
    const long count = countAllocations([&] {
      minimumNormTensions(d.A, w, fmin, fmax, TensionOptions{}, mn);
      ok += mn.ok();
      nearestTensions(d.A, w, fmin, fmax, fref, TensionOptions{}, mn);
      pottClosedFormTensions(d.A, w, fmin, fmax, tr);
      improvedPottClosedFormTensions(d.A, w, fmin, fmax, tr);
      if (n == m + 1) {
        crpmClosedFormTensions(d.A, w, fmin, fmax, tr);
        nullSpaceTensions(d.A, w, fmin, fmax, LambdaChoice::Centre, ns);
      }
      const SaturationResult s = saturationScaling(mn.f, fmax);
      ok += s.valid;
    });
    EXPECT_EQ(count, 0);
    EXPECT_GE(ok, 1);
  }
}

TEST(NoHeap, WrenchSetAndManipulabilityIndices) {
  static WrenchSetWorkspace ws;  // ~90 kB: made once, as a thread would
  for (const char* name : {"feriba3", "cddr", "cube2"}) {
    SCOPED_TRACE(name);
    const RobotModel r = loadRobot(name);
    KinematicsData d(r);
    ASSERT_EQ(inverseKinematics(r, r.home(), d), KinematicsStatus::Ok);
    const CableVector lo = CableVector::Zero(r.numCables());
    CableVector hi(r.numCables());
    for (int i = 0; i < r.numCables(); ++i) hi[i] = r.cable(i).f_max;
    ManipulabilityIndices mi;
    WrenchSetStatus st = WrenchSetStatus::NotComputed;
    double margin = 0;
    const long n = countAllocations([&] {
      st = availableWrenchSet(d.A, lo, hi, ws);
      margin = wrenchSetMargin(ws, Wrench::Zero(r.dof()));
      manipulabilityIndices(ws, forceDimensions(r.motion()), mi);
    });
    EXPECT_EQ(n, 0);
    EXPECT_EQ(st, WrenchSetStatus::Ok);
    EXPECT_GE(margin, 0.0);
  }
}

TEST(NoHeap, TrajectorySampling) {
  const Trajectory t = loadTrajectory("ennaiem_figure8");
  TrajectoryState st;
  TrajectoryStatus status = TrajectoryStatus::Empty;
  ASSERT_EQ(t.evaluate(0.0, st), TrajectoryStatus::Ok);  // sizes the state once
  int hint = 0;
  double sum = 0;
  const long n = countAllocations([&] {
    for (int k = 0; k <= 1000; ++k) {
      status = t.evaluate(t.startTime() + t.duration() * k / 1000.0, st, hint);
      sum += st.pose[0];
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(status, TrajectoryStatus::Ok);
  EXPECT_TRUE(std::isfinite(sum));
}

TEST(NoHeap, DynamicsAndSimulatorStep) {
  for (const char* name : {"sophia3", "ennaiem", "cube2"}) {
    SCOPED_TRACE(name);
    const RobotModel r = loadRobot(name);
    KinematicsData d(r);
    ASSERT_EQ(inverseKinematics(r, r.home(), d), KinematicsStatus::Ok);
    const Twist xi = Twist::Constant(r.dof(), 0.1), a = Twist::Constant(r.dof(), 0.2);
    const Wrench zero = Wrench::Zero(r.dof());
    Wrench w(r.dof());
    Simulator sim(r);
    const CableVector tau = CableVector::Constant(r.numCables(), 0.01);
    DynamicsStatus ds = DynamicsStatus::Ok;
    SimulatorStatus ss = SimulatorStatus::Ok;
    int ok = 0;
    const long n = countAllocations([&] {
      ds = inverseDynamics(r, d, xi, a, Vec3(0, 0, -9.81), zero, w);
      for (int k = 0; k < 100; ++k) ok += (ss = sim.step(tau, zero)) == SimulatorStatus::Ok;
    });
    EXPECT_EQ(n, 0);
    EXPECT_EQ(ds, DynamicsStatus::Ok);
    EXPECT_EQ(ok, 100) << static_cast<int>(ss);
    EXPECT_TRUE(w.allFinite());
  }
}

// One cycle of every controller (thesis 5.6, Ennaiem Fig. 12): pose estimates, force fields,
// tension distribution with scaling, block tracking and joint-space PID, 200 times.
TEST(NoHeap, ControlCycles) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  ForceController fc(m, d);
  PoseEstimator lm(m, d);
  PoseEstimatorOptions io;
  io.method = PoseEstimatorMethod::Involute;
  PoseEstimator inv(m, d, io);
  EllipticalForceTunnel tunnel(ForceTunnelParameters{});
  const VirtualWall wall;
  BlockTracker bt(m);
  const RobotModel e = loadRobot("ennaiem");
  const DriveMap de(e);
  JointControlOptions jo;
  jo.gains.kp = 1.0, jo.gains.ki = 1.0, jo.gains.kd = 0.01, jo.gains.output_limit = 2.0;
  JointPositionController jc(e, de, jo);
  const Trajectory traj = figureEight();
  Pose x = m.home();
  ForceCommand cmd;
  FieldOutput fo;
  BlockVector s;
  TrajectoryState ref;
  JointCommand jcmd;
  const CableVector q = CableVector::Zero(3), f = CableVector::Constant(3, 10.0);
  const CableVector q4 = CableVector::Zero(4);
  traj.evaluate(0.0, ref);
  jc.cycle(ref, e.homeBlocks(), 0.0, q4, q4, 1e-3, jcmd);  // sizes the outputs once
  fc.cycle(x, m.homeBlocks(), Wrench::Zero(2), 0.0, cmd);
  double sum = 0;
  const long n = countAllocations([&] {
    for (int k = 0; k < 200; ++k) {
      lm.estimate(q, f, m.homeBlocks(), x);
      inv.estimate(q, f, m.homeBlocks(), x);
      tunnel.startTask(Vec2(0, 0), Vec2(0.05, 0));
      tunnel.update(1e-3, Vec2(x[0], x[1]), fo);
      wall.evaluate(Vec2(-0.015, 0), Vec2::Zero(), fo);  // saturating: exercises the scaling
      fc.cycle(x, m.homeBlocks(), planarForceWrench(m.motion(), fo.force), 0.3, cmd);
      bt.cycle(x, 1e-3, s);
      traj.evaluate(k * 1e-3, ref);
      jc.cycle(ref, e.homeBlocks(), 0.0, q4, q4, 1e-3, jcmd);
      sum += nearestPointOnEllipse(tunnel.ellipse(), Vec2(0.1, 0.1)).distance;
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(std::isfinite(sum));
}

// Voltage-driven motors with brakes, the hand, the sensors and the multi-rate runner.
TEST(NoHeap, VoltageBrakesHandSensorsRunner) {
  for (const char* name : {"sophia3", "ennaiem", "cube2"}) {
    SCOPED_TRACE(name);
    const RobotModel r = loadRobot(name);
    const int n = r.numCables();
    SimulatorOptions so;
    so.dc_motor.inductance = 1e-3;
    Simulator sim(r, so);
    sim.reset(r.home(), CableVector::Constant(n, 5.0));
    HandOptions h;
    h.type = HandOptions::Type::SpringDamper;
    h.target = r.home();
    h.target[0] += 0.01;
    SensorOptions sen;
    sen.counts_per_turn_if_unknown = 64;
    Runner run(sim, RunOptions{}, sen, h);
    DriveCommand c;
    c.mode = DriveMode::Voltage;
    c.value = CableVector::Constant(n, 0.01);
    c.brake.set(0);
    Hand push(r, [&] {
      HandOptions p;
      p.type = HandOptions::Type::Push;
      p.end_time = 1;
      p.push = Wrench::Constant(r.dof(), 1.0);
      return p;
    }());
    Wrench w;
    int ok = 0;
    RunResult res;
    const long k = countAllocations([&] {
      for (int j = 0; j < 50; ++j) ok += sim.step(c, Wrench::Zero(r.dof())) == SimulatorStatus::Ok;
      push.wrench(0.3, sim.state().pose, sim.state().twist, w);
      res = run.run(0.02, [&](const SensorReadings& in, DriveCommand& out) {
        out.mode = DriveMode::Torque;
        for (int i = 0; i < n; ++i) out.value[i] = 0.001 * (in.motor_angle[i] + in.table_tilt);
      });
      Twist e;
      poseError(r.motion(), r.home(), sim.state().pose, e);
    });
    EXPECT_EQ(k, 0);
    EXPECT_EQ(ok, 50);
    EXPECT_TRUE(res.ok());
    EXPECT_EQ(res.control_cycles, 20);
  }
}

// Moving pulley-blocks: block set-points in the drive command (held and new), the servo, the
// cable length rates through dl/ds (cable damping on), the block readings and the tracker in the
// runner's control callback.
TEST(NoHeap, MovingBlocksInTheSimulatorAndRunner) {
  const RobotModel r = loadRobot("sophia3");
  SimulatorOptions so;
  so.cable_damping_time = 1e-3;
  Simulator sim(r, so);
  sim.reset(r.home(), CableVector::Constant(3, 20.0), r.homeBlocks());
  Runner run(sim);
  BlockTracker bt(r);
  DriveCommand c;
  c.value = CableVector::Zero(3);
  BlockVector target = r.homeBlocks();
  target[0] += 0.01;
  Pose x = r.home();
  x[0] = 0.02;
  int ok = 0;
  RunResult res;
  const long k = countAllocations([&] {
    c.block = target;
    for (int j = 0; j < 50; ++j) ok += sim.step(c, Wrench::Zero(2)) == SimulatorStatus::Ok;
    c.block.resize(0);  // hold
    for (int j = 0; j < 50; ++j) ok += sim.step(c, Wrench::Zero(2)) == SimulatorStatus::Ok;
    res = run.run(0.02, [&](const SensorReadings& in, DriveCommand& out) {
      bt.cycle(x, 1e-3, out.block);
      for (int i = 0; i < 3; ++i) out.value[i] = 1e-3 * in.motor_angle[i] + 1e-4 * in.block[0];
    });
  });
  EXPECT_EQ(k, 0);
  EXPECT_EQ(ok, 100);
  EXPECT_TRUE(res.ok());
  // 25 ms from rest at a_max = 7.5 m/s^2 covers at most 2.3 mm; it moved.
  EXPECT_GT(sim.state().block[0], r.homeBlocks()[0] + 1e-3);
}

/// The runtime's cycle on the simulated Sophia-3 and CUBE^2: calibrated, in a task, and through
/// an emergency stop; every cycle (runtime and simulated device) without a heap allocation.
void runtimeWithoutHeap(const char* robot) {
  const RobotModel m = loadRobot(robot);
  const RuntimeOptions ro = runtimeDefaults(m);
  const SimulatedBackendOptions so = simulatedDeviceOptions(m, ro);
  CableVector f;
  restTensions(m, m.home(), m.planeTilt(), m.device().limits.f_min, m.device().limits.f_max, f);
  SimulatedBackend sim(m, so, m.home(), f);
  Runtime rt(m, sim, ro);
  SimulatedPerson person(m);
  RuntimeEvent e;
  long events = 0;
  auto run = [&](long n) {
    for (long k = 0; k < n; ++k) {
      rt.cycle();
      sim.advance();
      person.observe(rt, sim);
      while (rt.nextEvent(e)) ++events;
    }
  };
  auto send = [&](DeviceEvent ev, const Pose& target) {
    HostCommand c;
    c.event = ev;
    c.target = target;
    rt.command(c);
  };
  const long perSecond = std::lround(1.0 / so.period);
  Pose none;
  // Power-up and calibration, counted too: the runtime allocates nothing after construction.
  const long k1 = countAllocations([&] {
    run(2);
    send(DeviceEvent::Enable, none);
    for (long k = 0; k < 60 * perSecond && rt.state() != DeviceState::WaitingForCalibrationOk &&
                     rt.state() != DeviceState::WaitingForCommands;
         ++k)
      run(1);
    if (rt.state() == DeviceState::WaitingForCalibrationOk) {
      run(3 * perSecond);
      send(DeviceEvent::CalibrationOk, none);
      run(perSecond / 2);
      send(DeviceEvent::Released, none);
      run(3 * perSecond);
    }
  });
  EXPECT_EQ(k1, 0);
  ASSERT_EQ(rt.state(), DeviceState::WaitingForCommands) << robot;
  Pose target = m.home();
  target[0] += 0.03;
  if (m.dof() == 2) target.resize(2);
  const long k2 = countAllocations([&] {
    send(DeviceEvent::StartTask, target);
    run(perSecond / 2);
    send(DeviceEvent::EmergencyStop, none);
    run(10);
  });
  EXPECT_EQ(k2, 0);
  EXPECT_EQ(rt.state(), DeviceState::Emergency);
  EXPECT_GT(events, 5);
}

TEST(NoHeap, RuntimeCycleSophia3) {
  runtimeWithoutHeap("sophia3");
}
TEST(NoHeap, RuntimeCycleCube2) {
  runtimeWithoutHeap("cube2");
}
