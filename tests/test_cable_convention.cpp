// One cable-length convention (docs/kinematics.md, "Which part of a cable stretches"): the whole
// length from the exit's reference over the pulley wrap to the attachment is under tension and
// stretches by the logarithmic law (thesis 5.21), with the series spring (5.27), in the simulator,
// the joint controller's elongation compensation (5.6.2) and the pose estimator. Checked end to
// end: Sophia-3 in static equilibrium at 60-100 N in the simulator, then the estimator from the
// encoders and the tensions recovers the pose.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cablekit/control/pose_estimator.hpp"
#include "cablekit/dynamics/sensors.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/kinematics/blocks.hpp"
#include "cablekit/kinematics/elongation.hpp"
#include "cablekit/statics/tension_distribution.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

/// Internal-force tensions of Sophia-3 at pose x and blocks s (A f = 0, the table flat) scaled so
/// that the largest is f_top.
CableVector internalTensions(const RobotModel& m, const Pose& x, const BlockVector& s,
                             double f_top) {
  KinematicsData k(m);
  EXPECT_EQ(inverseKinematics(m, x, s, k, kStructure), KinematicsStatus::Ok);
  // 2 x 3 structure matrix: its null vector is the cross product of the rows.
  const Eigen::Vector3d r0(k.A(0, 0), k.A(0, 1), k.A(0, 2)), r1(k.A(1, 0), k.A(1, 1), k.A(1, 2));
  Eigen::Vector3d nv = r0.cross(r1);
  if (nv.sum() < 0) nv = -nv;
  EXPECT_GT(nv.minCoeff(), 0.0);  // inside the wrench-closure region
  const CableVector f = nv / nv.maxCoeff() * f_top;
  return f;
}

}  // namespace

TEST(CableConvention, EstimatorRecoversTheSimulatedEquilibriumAt60To100N) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap drives(m);
  SimulatorOptions so;
  so.cable_damping_time = 2e-3;  // settles the platform's cable-spring modes
  double worst_lm = 0, worst_inv = 0, worst_free_span = 0, lowest = 1e9, highest = 0;
  for (const bool tracking : {false, true}) {
    for (const double f_top : {60.0, 80.0, 100.0}) {
      for (const auto& [xe, ye] : {std::pair{0.0, 0.0}, {0.05, 0.04}, {-0.06, -0.05}}) {
        SCOPED_TRACE(testing::Message() << "x " << xe << " y " << ye << " f " << f_top
                                        << (tracking ? " tracking" : " home"));
        Pose x(2);
        x << xe, ye;
        const BlockVector s = tracking ? trackingBlocks(m, x) : m.homeBlocks();
        const CableVector f = internalTensions(m, x, s, f_top);
        lowest = std::min(lowest, f.minCoeff()), highest = std::max(highest, f.maxCoeff());
        // Motors braked at the rest lengths of those tensions; start 1 mm off and let it settle.
        Simulator sim(m, so);
        sim.reset(x, f, s);
        SimulatorState st = sim.state();
        st.pose[0] += 1e-3;
        sim.setState(st);
        DriveCommand c;
        c.value = CableVector::Zero(3);
        c.brake.set();
        for (int k = 0; k < 20000; ++k)
          ASSERT_EQ(sim.step(c, Wrench::Zero(2)), SimulatorStatus::Ok);
        ASSERT_LT(sim.state().twist.norm(), 1e-6);
        const Pose truth = sim.state().pose;
        const CableVector tension = sim.outputs().tension;  // the measured tensions
        EXPECT_LT((tension - f).norm(), 1e-3 * f.norm());
        // Encoders (10000 and 8192 counts per motor turn: at most 7 um of cable per count).
        Sensors sen(m);
        SensorReadings r;
        sen.sample(sim, r);
        for (const auto method :
             {PoseEstimatorMethod::LevenbergMarquardt, PoseEstimatorMethod::Involute}) {
          PoseEstimatorOptions po;
          po.method = method;
          PoseEstimator est(m, drives, po);
          Pose got;
          const ForwardStatus fs = est.estimate(r.motor_angle, tension, r.block, got);
          ASSERT_EQ(fs, ForwardStatus::Converged);
          const double err = (got - truth).norm();
          (method == PoseEstimatorMethod::Involute ? worst_inv : worst_lm) =
              std::max(method == PoseEstimatorMethod::Involute ? worst_inv : worst_lm, err);
          EXPECT_LT(err, 0.1e-3);
        }
        // The free-span-only stretch of (5.22) (the pulley wrap unstretched) misses the pose by
        // about (f/EA) r w: millimetres at these tensions.
        InvoluteOptions io;
        io.tension_a = tension[0], io.tension_b = tension[1];
        CableVector rest(3);
        for (int i = 0; i < 3; ++i) rest[i] = drives.restLength(i, r.motor_angle[i]);
        ForwardResult fr;
        involuteForwardKinematics(m, rest, 0, 1, io, fr);
        ASSERT_EQ(fr.status, ForwardStatus::Converged);
        worst_free_span = std::max(worst_free_span, (fr.pose - truth).norm());
        EXPECT_GT((fr.pose - truth).norm(), 1e-3);
      }
    }
  }
  std::printf(
      "static equilibrium at %.1f..%.1f N: LM error %.4f mm, involute %.4f mm, free-span-only "
      "(5.22) %.3f mm\n",
      lowest, highest, worst_lm * 1e3, worst_inv * 1e3, worst_free_span * 1e3);
}

TEST(CableConvention, SimulatorTensionLawIsTheInverseOfTotalLength) {
  // The simulator's elastic tension at total length l and rest length l0 is the f with
  // totalLength(cable, l0, f) = l (thesis 5.21, 5.27) for cables with EA, with a series spring,
  // and both.
  const RobotModel m = loadRobot("sophia3");
  Simulator sim(m);
  for (int i = 0; i < 3; ++i) {
    const double l0 = 0.4;
    for (const double f : {1.0, 30.0, 100.0, 180.0, 250.0}) {  // strains 0.05 % to 13.6 %
      const double l = totalLength(m.cable(i), l0, f);
      double k = 0;
      EXPECT_NEAR(sim.elasticTension(i, l, l0, k), f, 1e-12 * f) << i << " " << f;
      // k = dl/df inverted, against a central difference of totalLength.
      const double df = 1e-3;
      const double dl = totalLength(m.cable(i), l0, f + df) - totalLength(m.cable(i), l0, f - df);
      EXPECT_NEAR(k, 2 * df / dl, 1e-6 * k) << i;
    }
    double k = 1;
    EXPECT_EQ(sim.elasticTension(i, 0.3, 0.4, k), 0.0);
    EXPECT_EQ(k, 0.0);
  }
}
