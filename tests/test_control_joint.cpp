// Joint-space position control: the PID law and its anti-windup against closed forms, and closed
// loops on the simulator: Ennaiem's figure-eight with and without feed-forward (Fig. 12), and the
// elongation compensation of thesis 5.6.2 on the tilted Sophia-3.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "cablekit/control/block_control.hpp"
#include "cablekit/control/joint_pid.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/error.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "support.hpp"

using namespace cablekit;

TEST(ControlPid, LawAndAntiWindupMatchClosedForms) {
  PidGains g;
  g.kp = 2.0, g.ki = 10.0, g.kd = 0.5;
  Pid pid(g);
  bool sat = false;
  // u = ff + kp e + ki (e dt) + kd e'
  EXPECT_NEAR(pid.update(0.1, -0.2, 1.0, 1e-3, sat), 1.0 + 0.2 + 10 * 1e-4 - 0.1, 1e-15);
  EXPECT_FALSE(sat);
  // Integral of a constant error: ki e t after n steps.
  pid.reset();
  double u = 0;
  for (int k = 0; k < 1000; ++k) u = pid.update(0.01, 0.0, 0.0, 1e-3, sat);
  EXPECT_NEAR(u, 2.0 * 0.01 + 10 * 0.01 * 1.0, 1e-12);
  // Output limit with conditional integration: the integrator stops while saturated.
  g.output_limit = 0.5;
  Pid lim(g);
  for (int k = 0; k < 5000; ++k) u = lim.update(0.2, 0.0, 0.0, 1e-3, sat);
  EXPECT_TRUE(sat);
  EXPECT_DOUBLE_EQ(u, 0.5);
  EXPECT_LT(g.ki * lim.integral(), 0.5 - 2.0 * 0.2 + 1e-2);  // not 10 * 0.2 * 5 s = 10 N m
  // So it leaves saturation as soon as the error reverses (no wind-up delay).
  u = lim.update(-0.05, 0.0, 0.0, 1e-3, sat);
  EXPECT_LT(u, 0.5);
  EXPECT_FALSE(sat);
  // Integral limit clamps |ki int| directly.
  g.output_limit = std::numeric_limits<double>::infinity();
  g.integral_limit = 0.3;
  Pid il(g);
  for (int k = 0; k < 5000; ++k) il.update(1.0, 0.0, 0.0, 1e-3, sat);
  EXPECT_NEAR(g.ki * il.integral(), 0.3, 1e-12);
  // Derivative filter: first-order response, rate_n = 1 - (Tf / (Tf + dt))^(n - 1) for a unit
  // step of the error rate after a first zero sample.
  PidGains d;
  d.kd = 1.0, d.derivative_filter_time = 0.01;
  Pid df(d);
  df.update(0.0, 0.0, 0.0, 1e-3, sat);
  for (int k = 1; k <= 20; ++k) u = df.update(0.0, 1.0, 0.0, 1e-3, sat);
  EXPECT_NEAR(u, 1 - std::pow(0.01 / 0.011, 20), 1e-12);
  PidGains bad;
  bad.kp = -1;
  EXPECT_FALSE(bad.validate().empty());
}

namespace {

/// Position errors of a joint-space controlled run of a trajectory on the simulator.
struct Tracking {
  double rms = 0, max = 0;
  int saturated = 0;
};

Tracking track(const RobotModel& model, const Trajectory& traj, const JointControlOptions& jo,
               double settle = 0.5) {
  const DriveMap drives(model);
  JointPositionController ctl(model, drives, jo);
  SimulatorOptions so;
  so.cable_damping_time = 1e-3;
  Simulator sim(model, so);
  TrajectoryState ref;
  traj.evaluate(traj.startTime(), ref);
  JointCommand cmd;
  ctl.setPoints(ref, model.homeBlocks(), model.planeTilt(), cmd);
  sim.reset(ref.pose, cmd.f_ff);
  Tracking t;
  double sum = 0;
  int n = 0, hint = 0;
  CableVector tau = cmd.torque_ff;
  for (int k = 0; sim.state().time < traj.duration() + settle; ++k) {
    if (k % 10 == 0) {  // 1 kHz control on 10 kHz physics
      traj.evaluate(traj.startTime() + sim.state().time, ref, hint);
      const JointControlStatus st =
          ctl.cycle(ref, model.homeBlocks(), model.planeTilt(), sim.state().motor_angle,
                    sim.state().motor_speed, 1e-3, cmd);
      if (st == JointControlStatus::Saturated) ++t.saturated;
      EXPECT_TRUE(st == JointControlStatus::Ok || st == JointControlStatus::Saturated)
          << toString(st);
      tau = cmd.torque;
      const double e = (sim.state().pose.head<2>() - ref.pose.head<2>()).norm();
      sum += e * e, ++n, t.max = std::max(t.max, e);
    }
    if (sim.step(tau, Wrench::Zero(model.dof())) != SimulatorStatus::Ok) {
      ADD_FAILURE() << "simulator step failed at t = " << sim.state().time;
      break;
    }
  }
  t.rms = std::sqrt(sum / std::max(n, 1));
  return t;
}

/// Gains from a target bandwidth wc of the drum (its inertia seen from the motor side).
PidGains gainsFor(const RobotModel& m, double wc) {
  const double I = 1e-4 / (m.cable(0).winch.gear_ratio * m.cable(0).winch.gear_ratio);
  PidGains g;
  g.kp = I * wc * wc, g.kd = 2 * I * wc, g.ki = g.kp * wc / 10;
  g.output_limit = 5.0;
  return g;
}

}  // namespace

TEST(ControlJoint, FigureEightTracksBetterWithFeedForward) {
  // Ennaiem Fig. 12: inverse kinematics to motor angles, feed-forward and PID; the figure-eight of
  // Fig. 4 (15 s). Feed-forward of the inverse-dynamics tensions against PID alone (CUBE² 15b).
  const RobotModel m = loadRobot("ennaiem");
  const Trajectory traj = figureEight();
  JointControlOptions jo;
  jo.gains = gainsFor(m, 25.0);
  jo.feed_forward = FeedForward::Dynamic;
  const Tracking ff = track(m, traj, jo);
  jo.feed_forward = FeedForward::None;
  const Tracking pid = track(m, traj, jo);
  std::printf(
      "figure-eight: feed-forward rms %.3f mm max %.3f mm; PID only rms %.3f mm max %.3f mm\n",
      ff.rms * 1e3, ff.max * 1e3, pid.rms * 1e3, pid.max * 1e3);
  EXPECT_LT(ff.rms, 1e-3);
  EXPECT_LT(ff.max, 0.5 * pid.max);
  EXPECT_LT(ff.rms, pid.rms);
}

TEST(ControlJoint, ElongationCompensationHoldsThePoseOnTheTiltedTable) {
  // Sophia-3 tilted by 30 deg, holding a pose: the cables carry the weight (5.46) and stretch
  // (EA = 1960 N, plus the spring). Set-points from the rest lengths under the feed-forward
  // tensions (5.21), (5.28) keep the pose; geometric set-points let it sag by the stretch.
  RobotSpec spec = loadRobot("sophia3").spec();
  spec.plane_tilt = 30 * std::numbers::pi / 180;
  const RobotModel m(spec);
  Pose x(2);
  x << 0.02, 0.03;
  Eigen::MatrixXd poses(2, 2);
  poses << 0.02, 0.02, 0.03, 0.03;
  const Trajectory hold(m.motion(), {0.0, 1.0}, poses);
  JointControlOptions jo;
  jo.gains = gainsFor(m, 40.0);
  jo.gains.output_limit = 10.0;
  jo.motor_gains.assign(3, jo.gains);
  jo.motor_gains[2].kp *= 1.0 / 49, jo.motor_gains[2].kd *= 1.0 / 49,
      jo.motor_gains[2].ki *= 1.0 / 49;
  jo.feed_forward = FeedForward::Static;
  jo.elongation_compensation = true;
  const Tracking with = track(m, hold, jo, 1.0);
  jo.elongation_compensation = false;
  const Tracking without = track(m, hold, jo, 1.0);
  std::printf("tilted hold: with compensation max %.3f mm, without %.3f mm\n", with.max * 1e3,
              without.max * 1e3);
  EXPECT_LT(with.max, 0.05e-3);
  EXPECT_GT(without.max, 0.5e-3);
}

TEST(ControlJoint, OptionsAreValidated) {
  const RobotModel m = loadRobot("ennaiem");
  const DriveMap d(m);
  JointControlOptions jo;
  jo.motor_gains.resize(2);
  try {
    JointPositionController c(m, d, jo);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("motor_gains"), std::string::npos) << e.what();
  }
  JointPositionController c(m, d, JointControlOptions{});
  TrajectoryState ref;
  ref.pose = Pose::Zero(3), ref.velocity = Pose::Zero(3), ref.acceleration = Pose::Zero(3);
  JointCommand out;
  EXPECT_EQ(c.cycle(ref, m.homeBlocks(), 0, CableVector::Zero(3), CableVector::Zero(4), 1e-3, out),
            JointControlStatus::WrongSize);
  ref.pose[0] = std::nan("");
  EXPECT_EQ(c.cycle(ref, m.homeBlocks(), 0, CableVector::Zero(4), CableVector::Zero(4), 1e-3, out),
            JointControlStatus::NonFinite);
  EXPECT_EQ(out.torque, CableVector::Zero(4));
}

TEST(ControlBlock, TrackingKeepsTheLowerCableOrthogonalToTheGuide) {
  // Thesis (3.24): the block follows x so that the lower cable stays orthogonal to its guide
  // (here without the block axis' own speed limit, so that every cycle reaches its target).
  const RobotModel sophia3 = loadRobot("sophia3");
  RobotSpec unlimited = sophia3.spec();
  unlimited.blocks[0].max_speed = std::numeric_limits<double>::infinity();
  const RobotModel m(unlimited);
  BlockTracker bt(m);
  KinematicsData k(m);
  const Vec3 dir = m.blocks()[0].guide.direction;
  for (const double xe : {-0.08, -0.02, 0.0, 0.05, 0.09}) {
    Pose x(2);
    x << xe, 0.03;
    BlockVector s;
    EXPECT_EQ(bt.cycle(x, 1e-3, s), BlockStatus::Tracking);
    ASSERT_EQ(inverseKinematics(m, x, s, k, kStructure), KinematicsStatus::Ok);
    EXPECT_NEAR(k.unit_vectors.col(2).dot(dir), 0.0, 1e-12) << xe;
    EXPECT_NEAR(s[0], xe + 0.023, 1e-12);  // the tangent point under the hand (pulley radius)
  }
  // Beyond the travel the set-point stops at the end of the guide.
  Pose far(2);
  far << 0.16, 0.0;
  BlockVector s;
  EXPECT_EQ(bt.cycle(far, 1e-3, s), BlockStatus::AtLimit);
  EXPECT_DOUBLE_EQ(s[0], 0.17);
  // A speed limit: the set-point moves by at most max_speed dt per cycle.
  BlockTrackingOptions o;
  o.max_speed = 0.1;
  BlockTracker slow(m, o);
  Pose x(2);
  x << 0.05, 0.0;
  EXPECT_EQ(slow.cycle(x, 1e-3, s), BlockStatus::RateLimited);
  EXPECT_NEAR(s[0], m.homeBlocks()[0] + 1e-4, 1e-15);
  Pose bad(2);
  bad << std::nan(""), 0;
  EXPECT_EQ(slow.cycle(bad, 1e-3, s), BlockStatus::NonFinite);
  EXPECT_NEAR(s[0], m.homeBlocks()[0] + 1e-4, 1e-15);
  // Without an option the block's own max_speed limits it: Sophia-3's 0.75 m/s (thesis 4.4).
  BlockTracker own(sophia3);
  EXPECT_EQ(own.cycle(x, 1e-3, s), BlockStatus::RateLimited);
  EXPECT_NEAR(s[0], sophia3.homeBlocks()[0] + 0.75e-3, 1e-15);
  // An option below it wins.
  BlockTracker slower(sophia3, o);
  EXPECT_EQ(slower.cycle(x, 1e-3, s), BlockStatus::RateLimited);
  EXPECT_NEAR(s[0], sophia3.homeBlocks()[0] + 1e-4, 1e-15);
}
