// Moving pulley-blocks in the simulator (Sophia-3, thesis 3.24, 4.4, 5.4): the block axis as a
// position-mode servo (first-order lag, speed and acceleration limits, guide ends), the cable exit
// moving with the block at every step, the block in the state and the readings, and the closed
// loop: joint-space control of the hexagon exercise with the block tracking the end-effector
// against the block held at home.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

#include "cablekit/control/block_control.hpp"
#include "cablekit/control/joint_pid.hpp"
#include "cablekit/dynamics/run.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/blocks.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

/// Sophia-3 with its block axis limited to v_max and a_max (infinite: none).
RobotModel sophiaWithBlockLimits(double v_max, double a_max) {
  RobotSpec s = loadRobot("sophia3").spec();
  s.blocks[0].max_speed = v_max, s.blocks[0].max_acceleration = a_max;
  return RobotModel(s);
}

/// Sophia-3 (or model) with slack cables (the platform stays put, the block moves freely along its
/// guide).
struct SlackSophia {
  RobotModel m;
  SimulatorOptions so;
  Simulator sim;
  DriveCommand c;
  explicit SlackSophia(const BlockServo& servo, RobotModel model = loadRobot("sophia3"))
      : m(std::move(model)),
        so([&] {
          SimulatorOptions o;
          o.block_servo = servo;
          return o;
        }()),
        sim(m, so) {
    c.value = CableVector::Zero(3);
  }
};

}  // namespace

TEST(SimulatorBlocks, ServoIsAFirstOrderLagWithLimits) {
  // Without limits the explicit step s += h (s_cmd - s) / T leaves (1 - h/T)^k of the error
  // after k steps.
  BlockServo servo;
  servo.time_constant = 0.01;
  const double inf = std::numeric_limits<double>::infinity();
  SlackSophia a(servo, sophiaWithBlockLimits(inf, inf));
  const double h = a.so.time_step, s0 = a.m.homeBlocks()[0], ds = 0.02;
  a.c.block = a.m.homeBlocks();
  a.c.block[0] += ds;
  for (int k = 1; k <= 300; ++k) {
    ASSERT_EQ(a.sim.step(a.c, Wrench::Zero(2)), SimulatorStatus::Ok);
    if (k % 50 == 0) {
      EXPECT_NEAR(a.sim.state().block[0] - s0, ds * (1 - std::pow(1 - h / 0.01, k)), 1e-15) << k;
    }
  }
  EXPECT_EQ(a.sim.state().block_setpoint[0], s0 + ds);
  // An empty command holds the set-point: the block keeps converging.
  a.c.block.resize(0);
  for (int k = 0; k < 5000; ++k) ASSERT_EQ(a.sim.step(a.c, Wrench::Zero(2)), SimulatorStatus::Ok);
  EXPECT_NEAR(a.sim.state().block[0], s0 + ds, 1e-12);  // 0.99^5300 ds = 1e-25 m left
  // The cable exit went with the block: the lengths are those of IK with the block moved.
  KinematicsData kd(a.m);
  ASSERT_EQ(inverseKinematics(a.m, a.sim.state().pose, a.sim.state().block, kd, kLengthsOnly),
            KinematicsStatus::Ok);
  a.sim.step(a.c, Wrench::Zero(2));
  EXPECT_NEAR((a.sim.outputs().length - kd.length).norm(), 0.0, 1e-12);
  KinematicsData home(a.m);
  ASSERT_EQ(inverseKinematics(a.m, a.sim.state().pose, home, kLengthsOnly), KinematicsStatus::Ok);
  // The lower cable was vertical at home: moving its exit by ds sideways lengthens it by about
  // ds^2 / (2 l).
  const double grow = ds * ds / (2 * home.length[2]);
  EXPECT_GT(a.sim.outputs().length[2] - home.length[2], 0.5 * grow);

  // Sophia-3's block axis (its file: 0.75 m/s, 7.5 m/s^2, thesis 4.4): a 147 mm move accelerates
  // at a_max, cruises at v_max and brakes at a_max onto the set-point; a set-point beyond the guide
  // stops at its end.
  SlackSophia b(BlockServo{});
  ASSERT_EQ(b.m.blocks()[0].max_speed, 0.75);
  ASSERT_EQ(b.m.blocks()[0].max_acceleration, 7.5);
  b.c.block = BlockVector::Constant(1, 1.0);  // beyond max = 0.17 m: clipped
  double vmax = 0, prev = b.sim.state().block_speed[0];
  for (int k = 0; k < 10000; ++k) {
    ASSERT_EQ(b.sim.step(b.c, Wrench::Zero(2)), SimulatorStatus::Ok);
    const double v = b.sim.state().block_speed[0];
    EXPECT_LE(std::abs(v - prev), 7.5 * h * (1 + 1e-12));
    vmax = std::max(vmax, std::abs(v));
    prev = v;
  }
  EXPECT_EQ(b.sim.state().block_setpoint[0], b.m.blocks()[0].guide.max);
  EXPECT_NEAR(b.sim.state().block[0], b.m.blocks()[0].guide.max, 1e-9);
  EXPECT_LE(vmax, 0.75);
  // From 23 mm to 170 mm (147 mm): accelerating to 0.75 m/s takes 37.5 mm, so it cruises.
  EXPECT_GT(vmax, 0.75 * 0.99);

  // Wrong size and non-finite set-points are refused and leave the state unchanged.
  const SimulatorState before = b.sim.state();
  b.c.block = BlockVector::Zero(2);
  EXPECT_EQ(b.sim.step(b.c, Wrench::Zero(2)), SimulatorStatus::WrongSize);
  b.c.block = BlockVector::Constant(1, std::nan(""));
  EXPECT_EQ(b.sim.step(b.c, Wrench::Zero(2)), SimulatorStatus::NonFinite);
  EXPECT_EQ(b.sim.state().block, before.block);
  EXPECT_EQ(b.sim.state().time, before.time);
  BlockServo bad;
  bad.time_constant = -1;
  SimulatorOptions o;
  o.block_servo = bad;
  EXPECT_THROW(Simulator(b.m, o), Error);
}

TEST(SimulatorBlocks, ResetAndSetStateTakeTheBlocks) {
  const RobotModel m = loadRobot("sophia3");
  Simulator sim(m);
  const CableVector f = CableVector::Constant(3, 30.0);
  BlockVector s(1);
  s << 0.05;
  Pose x(2);
  x << 0.027, 0.01;
  sim.reset(x, f, s);
  EXPECT_EQ(sim.state().block[0], 0.05);
  EXPECT_EQ(sim.state().block_setpoint[0], 0.05);
  // The rest lengths were set with the block there: the tensions are the requested ones.
  EXPECT_LT((sim.outputs().tension - f).norm(), 1e-9);
  // setState without blocks puts them at home.
  SimulatorState st = sim.state();
  st.block.resize(0), st.block_speed.resize(0), st.block_setpoint.resize(0);
  sim.setState(st);
  EXPECT_EQ(sim.state().block, m.homeBlocks());
  EXPECT_EQ(sim.state().block_setpoint, m.homeBlocks());
  st.block = BlockVector::Zero(2);
  EXPECT_THROW(sim.setState(st), Error);
  // The sensors read the block coordinates.
  sim.reset(x, f, s);
  Sensors sen(m);
  SensorReadings r;
  sen.sample(sim, r);
  ASSERT_EQ(r.block.size(), 1);
  EXPECT_EQ(r.block[0], 0.05);
}

namespace {

/// What a closed-loop run of the hexagon measured.
struct BlockRun {
  double max_angle = 0;         ///< Largest |angle| between the lower cable and the guide normal.
  double max_x_error = 0;       ///< Largest |x - x_ref| at the samples (m).
  double max_error = 0;         ///< Largest |p - p_ref| (m).
  double min_free = 1e9;        ///< Shortest free span of the lower cable (m).
  double f_lo = 1e9, f_hi = 0;  ///< Extreme tensions (N).
  double worst_ratio = 0;       ///< Largest max/min tension ratio at a sample.
  double max_block_lag = 0;     ///< Largest |s - s_setpoint| (m).
};

BlockRun runHexagon(bool track) {
  const RobotModel m = loadRobot("sophia3");
  const Trajectory traj = loadTrajectory("polygon_sophia3");
  const DriveMap drives(m);
  JointControlOptions jo;
  // Bandwidth 40 rad/s on the upper drums' inertia (direct drive), scaled by 1/G^2 for the lower
  // gear-motor, as in tests/test_control_joint.cpp.
  PidGains g;
  const double I = 1e-4, wc = 40.0;
  g.kp = I * wc * wc, g.kd = 2 * I * wc, g.ki = g.kp * wc / 10, g.output_limit = 10.0;
  jo.motor_gains.assign(3, g);
  const double G2 = 49.0;
  jo.motor_gains[2].kp /= G2, jo.motor_gains[2].kd /= G2, jo.motor_gains[2].ki /= G2;
  jo.feed_forward = FeedForward::Dynamic;
  JointPositionController ctl(m, drives, jo);
  SimulatorOptions so;
  so.cable_damping_time = 1e-3;
  Simulator sim(m, so);
  BlockTracker bt(m);  // within the block's own max_speed, 0.75 m/s

  TrajectoryState ref;
  traj.evaluate(traj.startTime(), ref);
  const BlockVector s0 = track ? trackingBlocks(m, ref.pose) : m.homeBlocks();
  bt.reset(s0);
  JointCommand jc;
  ctl.setPoints(ref, s0, 0.0, jc);
  sim.reset(ref.pose, jc.f_ff, s0);
  RunOptions ro;
  Runner run(sim, ro);
  const double Tc = ro.control_period;
  int hint = 0;
  BlockRun out;
  KinematicsData kd(m);
  const Vec3 dir = m.blocks()[0].guide.direction;
  auto control = [&](const SensorReadings& r, DriveCommand& c) {
    traj.evaluate(traj.startTime() + r.time, ref, hint);
    if (track) bt.cycle(ref.pose, Tc, c.block);  // Controllo Vite on the reference
    ctl.cycle(ref, r.block, 0.0, r.motor_angle, r.motor_speed, Tc, jc);
    c.value = jc.torque;
    const SimulatorState& s = sim.state();
    const double ex = s.pose[0] - ref.pose[0], ey = s.pose[1] - ref.pose[1];
    out.max_x_error = std::max(out.max_x_error, std::abs(ex));
    out.max_error = std::max(out.max_error, std::hypot(ex, ey));
  };
  auto observe = [&](const Runner& rr) {
    const SimulatorState& s = rr.simulator().state();
    if (inverseKinematics(m, s.pose, s.block, kd, kStructure) != KinematicsStatus::Ok) return;
    out.max_angle = std::max(out.max_angle,
                             std::asin(std::min(1.0, std::abs(kd.unit_vectors.col(2).dot(dir)))));
    out.min_free = std::min(out.min_free, kd.free_length[2]);
    const CableVector& f = rr.simulator().outputs().tension;
    out.f_lo = std::min(out.f_lo, f.minCoeff()), out.f_hi = std::max(out.f_hi, f.maxCoeff());
    out.worst_ratio = std::max(out.worst_ratio, f.maxCoeff() / std::max(f.minCoeff(), 1e-9));
    out.max_block_lag = std::max(out.max_block_lag, std::abs(s.block[0] - s.block_setpoint[0]));
  };
  const RunResult res = run.run(traj.duration(), control, observe);
  EXPECT_TRUE(res.ok()) << toString(res.status);
  return out;
}

}  // namespace

TEST(SimulatorBlocks, TrackingBlockKeepsTheLowerCableOrthogonalInClosedLoop) {
  // Hexagon reaching (thesis 5.6.4: 100 mm minimum-jerk moves in 2.4 s) under joint-space control
  // (dynamic feed-forward, PID on the encoders), the block following the reference through the
  // tracker (3.24) and the servo.
  const Trajectory traj = loadTrajectory("polygon_sophia3");
  const BlockRun t = runHexagon(true), h = runHexagon(false);
  std::printf(
      "hexagon, block tracking: max angle %.3f deg, block lag %.3f mm, |e| %.3f mm, tensions "
      "%.1f..%.1f N, worst max/min %.2f\n",
      t.max_angle * 180 / std::numbers::pi, t.max_block_lag * 1e3, t.max_error * 1e3, t.f_lo,
      t.f_hi, t.worst_ratio);
  std::printf(
      "hexagon, block at home: max angle %.3f deg, |e| %.3f mm, tensions %.1f..%.1f N, worst "
      "max/min %.2f\n",
      h.max_angle * 180 / std::numbers::pi, h.max_error * 1e3, h.f_lo, h.f_hi, h.worst_ratio);

  // Tolerance from the lags. The set-point is the tracked coordinate of the reference sampled
  // every T_c and held (lag <= v T_c); the servo lags a ramp of speed v by v T (first order, time
  // constant T; the acceleration limit is not reached: a_ref << 7.5 m/s^2); the platform's x is
  // off the reference by e_x. So the block is off the orthogonal coordinate of the actual pose by
  // at most v_max (T + T_c) + e_x, seen at the shortest lower-cable span l_min.
  const TrajectorySummary sum = summarize(traj);
  const double v_max = sum.peak_velocity[0];  // the block follows x
  const double T = BlockServo{}.time_constant, Tc = RunOptions{}.control_period;
  const double bound = std::atan((v_max * (T + Tc) + t.max_x_error) / t.min_free);
  std::printf("  bound %.3f deg (v_max %.1f mm/s, e_x %.3f mm, l_min %.1f mm)\n",
              bound * 180 / std::numbers::pi, v_max * 1e3, t.max_x_error * 1e3, t.min_free * 1e3);
  EXPECT_LT(t.max_angle, bound);
  EXPECT_LT(t.max_block_lag, v_max * (T + Tc));
  // Held at home the lower cable swings with x: at the hexagon's x = +-86.6 mm it leans by about
  // atan(86.6 mm / span), many times the tracking bound.
  EXPECT_GT(h.max_angle, 5 * bound);
  // Tensions stay feasible (taut, within the motors' 94 N) in both runs, and tracking narrows
  // their spread (the design reason for the moving block, thesis 3.2.3).
  const RobotModel m = loadRobot("sophia3");
  for (const BlockRun* r : {&t, &h}) {
    EXPECT_GT(r->f_lo, 0.5 * m.cable(0).f_min);
    EXPECT_LT(r->f_hi, m.cable(0).f_max);
  }
  EXPECT_LT(t.worst_ratio, h.worst_ratio);
}
