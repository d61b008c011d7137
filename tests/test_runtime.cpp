// The device runtime on the simulated devices: whole therapies (Sophia-3 homing, both calibration
// steps and the polygon in the tunnel; CUBE^2 autotuning from unknown encoders and start poses;
// Ennaiem's figure-eight), the calibration's accuracy against the simulator's truth, refused
// commands, and the limits applied last.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cablekit/dynamics/platform.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "cablekit/trajectory/trajectory.hpp"
#include "runtime_rig.hpp"

namespace cablekit {
namespace {

using test::RuntimeRig;
using S = DeviceState;
using E = DeviceEvent;

/// The states the run went through, in order (each once per visit).
std::vector<S> path(const RuntimeRig& r) {
  std::vector<S> p = {S::SwitchingOn};
  for (const auto& e : r.of(RuntimeEvent::Kind::Transition)) p.push_back(e.to);
  return p;
}

TEST(RuntimeSophia3, HomesCalibratesInTwoStepsAndFindsThePoseWithinHalfAMillimetre) {
  for (std::uint64_t seed : {1u, 7u, 42u}) {
    SCOPED_TRACE(seed);
    RuntimeRig r("sophia3", seed);
    ASSERT_TRUE(r.calibrate()) << toString(r.runtime->state());
    const std::vector<S> expected = {S::SwitchingOn,
                                     S::WaitingForEnable,
                                     S::WaitingForCalibration,
                                     S::Homing,
                                     S::WaitingForCalibrationOk,
                                     S::WaitingForRelease,
                                     S::WaitingForCommands};
    EXPECT_EQ(path(r), expected);
    EXPECT_TRUE(r.of(RuntimeEvent::Kind::Fault).empty());
    // The homed block frame is the true one: the offset found (reading - truth) undoes the
    // simulated encoder zero (reading = truth - offset).
    EXPECT_NEAR(r.runtime->blockOffsets()[0], -r.backend->blockOffsets()[0], 2e-5);
    r.wait(0.5);
    EXPECT_LT(r.estimateError(), 5e-4) << r.runtime->estimate().transpose();
  }
}

TEST(RuntimeSophia3, EightReachingTasksInTheTunnelThenEndOfTherapy) {
  RuntimeRig r("sophia3", 3);
  ASSERT_TRUE(r.calibrate());
  const Trajectory polygon = loadTrajectory("polygon_sophia3");
  const std::vector<Pose> targets = exerciseTargets(polygon);
  ASSERT_EQ(targets.size(), 8u);  // six vertices, the first again, home (thesis 5.6.4)
  r.send(E::StartTask, {}, &polygon);
  EXPECT_EQ(r.runtime->state(), S::TrajectoryControl);
  for (int k = 0; k < 400 * 1000 && r.runtime->state() != S::Emergency; ++k) {
    r.run(1);
    if (r.runtime->state() == S::TaskCompleted && r.runtime->task() == 7) break;
  }
  ASSERT_EQ(r.runtime->state(), S::TaskCompleted);
  // Every target was reached: the true end-effector within the tunnel's end circle + 5 mm of it
  // when its task ended.
  int reached = 0;
  for (const auto& e : r.of(RuntimeEvent::Kind::Info))
    if (std::string(e.cause) == "target reached") {
      const RuntimeRow& row = r.rows[static_cast<size_t>(e.cycle)];
      const Pose& t = targets[static_cast<size_t>(e.task)];
      EXPECT_LT((row.truth.head(2) - t.head(2)).norm(), 0.02 + 0.005 + 1e-3) << e.task;
      ++reached;
    }
  EXPECT_EQ(reached, 8);
  r.send(E::EndTherapy);
  EXPECT_EQ(r.runtime->state(), S::WaitingForCommands);
  const DeviceSpec& d = r.model.device();
  EXPECT_LE(r.runtime->maxCommandedTension(), d.limits.f_max.maxCoeff() + 1e-9);
  for (const auto& row : r.rows)
    for (int i = 0; i < row.commanded.size(); ++i)
      if (!row.inhibited) {
        EXPECT_GE(row.commanded[i], d.limits.f_min[i] - 1e-9);
        EXPECT_LE(row.commanded[i], d.limits.f_max[i] + 1e-9);
      }
  EXPECT_TRUE(r.of(RuntimeEvent::Kind::Fault).empty());
}

TEST(RuntimeCube2, AutotunesHomeFromUnknownEncodersAndStartPoses) {
  const double mm = 1e-3;
  const double starts[][3] = {{20, -15, 10}, {-30, 25, -20}, {0, 0, 35}};
  int seed = 11;
  for (const auto& p : starts) {
    Pose x = Pose::Zero(6);
    x << p[0] * mm, p[1] * mm, p[2] * mm, 0, 0, 0;
    RuntimeRig r("cube2", static_cast<std::uint64_t>(seed++), x);
    ASSERT_TRUE(r.calibrate()) << toString(r.runtime->state());
    EXPECT_EQ(path(r), (std::vector<S>{S::SwitchingOn, S::WaitingForEnable, S::Autotuning,
                                       S::WaitingForCommands}));
    r.wait(0.3);
    EXPECT_LT(r.estimateError(), 5e-4) << "start " << x.transpose();
    // At home, as the paper's autotuning promises.
    EXPECT_LT(r.backend->trueState()->pose.head(3).norm(), 2e-3);
    EXPECT_TRUE(r.of(RuntimeEvent::Kind::Fault).empty());
  }
}

// CUBE^2's session (Sec. 6): autotuning from an unknown start, then its four exercises one after
// the other, without a fault, each ending where it started (home) within 2 mm.
TEST(RuntimeCube2, RunsItsFourExercisesAfterAutotuning) {
  Pose x = Pose::Zero(6);
  x << 0.02, -0.015, 0.01, 0, 0, 0;
  RuntimeRig r("cube2", 5, x);
  ASSERT_TRUE(r.calibrate());
  for (const char* name : {"cube2_shoulder_flexion", "cube2_elbow_flexion",
                           "cube2_horizontal_abduction", "cube2_frontal_circle"}) {
    SCOPED_TRACE(name);
    const Trajectory ex = loadTrajectory(name);
    r.send(E::StartTask, {}, &ex);
    ASSERT_EQ(r.runtime->state(), S::TrajectoryControl);
    const bool done = r.until(S::TaskCompleted, ex.duration() + 10.0);
    for (const auto& e : r.of(RuntimeEvent::Kind::Fault))
      ADD_FAILURE() << toString(e.fault.kind) << " at " << e.time << " s, cable " << e.fault.cable
                    << ": " << e.fault.value << " against " << e.fault.threshold;
    ASSERT_TRUE(done) << toString(r.runtime->state());
    r.wait(0.5);
    const Pose end = ex.poses().col(ex.size() - 1);
    EXPECT_LT((r.backend->trueState()->pose.head(3) - end.head(3)).norm(), 2e-3);
  }
  EXPECT_TRUE(r.of(RuntimeEvent::Kind::Fault).empty());
}

TEST(RuntimeEnnaiem, FigureEightAfterAKnownHomeCalibration) {
  RuntimeRig r("ennaiem", 2);
  ASSERT_TRUE(r.calibrate());
  EXPECT_EQ(path(r), (std::vector<S>{S::SwitchingOn, S::WaitingForEnable,
                                     S::WaitingForCalibrationOk, S::WaitingForCommands}));
  EXPECT_LT(r.estimateError(), 5e-4);
  const Trajectory ex = loadTrajectory("ennaiem_figure8");
  r.send(E::StartTask, {}, &ex);
  ASSERT_TRUE(r.until(S::TaskCompleted, ex.duration() + 5.0)) << toString(r.runtime->state());
  EXPECT_TRUE(r.of(RuntimeEvent::Kind::Fault).empty());
}

TEST(Runtime, RefusesMotionBeforeCalibrationAndSaysWhy) {
  RuntimeRig r("sophia3", 1);
  r.run(2);
  Pose t(2);
  t << 0.05, 0.0;
  r.send(E::StartTask, t);
  EXPECT_EQ(r.runtime->state(), S::WaitingForEnable);
  const auto cmds = r.of(RuntimeEvent::Kind::Command);
  ASSERT_FALSE(cmds.empty());
  EXPECT_EQ(cmds.back().outcome, RuleKind::Refused);
  EXPECT_NE(std::string(cmds.back().cause).find("enable"), std::string::npos);
  // Drives stay inhibited and every brake on while waiting for enable.
  for (const auto& row : r.rows) EXPECT_TRUE(row.inhibited);
}

TEST(Runtime, EmergencyStopInhibitsAtOnceAndTheRestoreRecalibrates) {
  RuntimeRig r("ennaiem", 4);
  ASSERT_TRUE(r.calibrate());
  r.send(E::EmergencyStop);
  EXPECT_EQ(r.runtime->state(), S::Emergency);
  EXPECT_TRUE(r.rows.back().inhibited);  // the cycle that took the command
  r.send(E::Start);
  EXPECT_EQ(r.runtime->state(), S::Emergency);  // start without reset: refused
  r.send(E::Reset);
  r.send(E::Start);
  EXPECT_EQ(r.runtime->state(), S::WaitingForCalibrationOk);
  EXPECT_FALSE(r.runtime->calibrated());
  r.wait(3.0);
  r.send(E::CalibrationOk);
  EXPECT_EQ(r.runtime->state(), S::WaitingForCommands);
  EXPECT_LT(r.estimateError(), 5e-4);
}

// restTensions: the cables balance the weight at the pose (A f = -w_gravity) within the bounds;
// false when no tensions within the bounds exist.
TEST(RestTensions, BalanceTheWeightWithinTheDeviceBoundsAndFailOutOfReach) {
  for (const char* name : {"sophia3", "cube2", "ennaiem"}) {
    SCOPED_TRACE(name);
    const RobotModel m = loadRobot(name);
    const DeviceLimits& L = m.device().limits;
    CableVector f;
    ASSERT_TRUE(restTensions(m, m.home(), m.planeTilt(), L.f_min, L.f_max, f));
    KinematicsData kin(m);
    ASSERT_EQ(inverseKinematics(m, m.home(), m.homeBlocks(), kin, kStructure),
              KinematicsStatus::Ok);
    Wrench g;
    gravityWrench(m, rotationMatrix(m.motion(), m.home()), tiltedGravity(m, m.planeTilt()), g);
    EXPECT_LT((kin.A * f + g).norm(), 1e-6 * (1 + g.norm())) << "A f = " << (kin.A * f).transpose();
    for (int i = 0; i < m.numCables(); ++i) {
      EXPECT_GE(f[i], L.f_min[i] - 1e-9);
      EXPECT_LE(f[i], L.f_max[i] + 1e-9);
    }
    // Lower bounds above the upper ones: nothing holds the pose; f is left at the lower bounds.
    CableVector lo = L.f_max + CableVector::Constant(m.numCables(), 1.0);
    EXPECT_FALSE(restTensions(m, m.home(), m.planeTilt(), lo, L.f_max, f));
    EXPECT_EQ(f, lo);
  }
}

// A task may name its controller: Sophia-3 reaches a point under joint control, then home again in
// the tunnel, without a fault; a controller the runtime was not built with is refused with the
// reason, and nothing changes.
TEST(RuntimeSophia3, TasksSwitchBetweenTheControllersTheRuntimeWasBuiltWith) {
  RuntimeRig r("sophia3", 2);
  r.options.alternatives = {ControllerType::Joint};
  r.runtime = std::make_unique<Runtime>(r.model, *r.backend, r.options);
  ASSERT_TRUE(r.calibrate());
  auto task = [&](const Pose& target, ControllerType type) {
    HostCommand c;
    c.event = E::StartTask;
    c.target = target;
    c.controller = type;
    c.id = r.next_id++;
    r.runtime->command(c);
    r.run(1);
  };
  // Runs until the runtime reports the target reached (true) or `timeout` s pass.
  auto reached = [&](double timeout) {
    const size_t from = r.events.size();
    for (long k = 0; k < std::lround(timeout / r.device.period); ++k) {
      r.run(1);
      for (size_t i = from; i < r.events.size(); ++i)
        if (r.events[i].kind == RuntimeEvent::Kind::Info &&
            std::string(r.events[i].cause) == "target reached")
          return true;
    }
    return false;
  };
  Pose right = r.model.home();
  right[0] += 0.03;
  task(right, ControllerType::Joint);
  ASSERT_EQ(r.runtime->state(), S::TrajectoryControl);
  EXPECT_EQ(r.runtime->controller().spec().type, ControllerType::Joint);
  ASSERT_TRUE(reached(10.0));
  EXPECT_LT((r.backend->trueState()->pose.head(2) - right.head(2)).norm(), 0.006);
  r.send(E::TaskReached);
  ASSERT_EQ(r.runtime->state(), S::TaskCompleted);
  task(r.model.home(), ControllerType::Tunnel);
  EXPECT_EQ(r.runtime->state(), S::TrajectoryControl);
  EXPECT_EQ(r.runtime->controller().spec().type, ControllerType::Tunnel);
  ASSERT_TRUE(reached(20.0)) << toString(r.runtime->state()) << " true "
                             << r.backend->trueState()->pose.transpose() << " reference "
                             << r.runtime->controller().reference().transpose() << " task "
                             << r.runtime->task() << "/" << r.runtime->tasks();
  EXPECT_LT((r.backend->trueState()->pose.head(2) - r.model.home().head(2)).norm(), 0.026);
  r.send(E::TaskReached);
  ASSERT_EQ(r.runtime->state(), S::TaskCompleted);
  EXPECT_TRUE(r.of(RuntimeEvent::Kind::Fault).empty());
  // Not built with the force controller: refused, still completed, still the tunnel.
  const size_t before = r.events.size();
  task(right, ControllerType::Force);
  EXPECT_EQ(r.runtime->state(), S::TaskCompleted);
  EXPECT_EQ(r.runtime->controller().spec().type, ControllerType::Tunnel);
  bool refused = false;
  for (size_t k = before; k < r.events.size(); ++k)
    refused = refused ||
              (r.events[k].kind == RuntimeEvent::Kind::Command &&
               r.events[k].outcome == RuleKind::Refused &&
               std::string(r.events[k].cause).find("without that controller") != std::string::npos);
  EXPECT_TRUE(refused);
}
}  // namespace
}  // namespace cablekit
