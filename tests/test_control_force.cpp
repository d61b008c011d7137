// Torque-mode force control (thesis 5.6.5): tensions against the CRPM closed form (5.44)-(5.45),
// saturation modes against the directions they promise, gravity compensation against (5.46),
// the position-mode set-point against (5.27)-(5.28), and the pose estimator (5.6.1-5.6.2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "cablekit/control/drives.hpp"
#include "cablekit/control/force_control.hpp"
#include "cablekit/control/force_field.hpp"
#include "cablekit/control/pose_estimator.hpp"
#include "cablekit/dynamics/platform.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/elongation.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

double angleOf(const Wrench& w) {
  return std::atan2(w[1], w[0]);
}

ForceControlOptions section57(SaturationMode mode) {
  ForceControlOptions o;
  o.saturation = mode;
  o.f_min = CableVector::Constant(3, 5.0);  // thesis 5.7
  o.f_max = CableVector::Constant(3, 100.0);
  return o;
}

Pose at(double x, double y) {
  Pose p(2);
  p << x, y;
  return p;
}

}  // namespace

TEST(ControlForceControl, DriveMapInvertsTheWinchLaws) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  ASSERT_EQ(d.size(), 3);
  // Lower cable: gear 7, drum 23 mm; zero angle = unstretched at home (home length - spring L0).
  KinematicsData k(m);
  ASSERT_EQ(inverseKinematics(m, m.home(), k, kLengthsOnly), KinematicsStatus::Ok);
  EXPECT_NEAR(d.restLengthAtZero()[2], k.length[2] - 0.0221, 1e-15);
  EXPECT_NEAR(d.motorAngle(2, d.restLengthAtZero()[2] + 0.023), 7.0, 1e-12);
  EXPECT_NEAR(d.restLength(2, d.motorAngle(2, 0.4)), 0.4, 1e-15);
  EXPECT_NEAR(d.torque(2, 70.0), 0.023 * 70 / 7, 1e-15);
  EXPECT_NEAR(d.tension(2, d.torque(2, 33.0)), 33.0, 1e-12);
  // A robot file without a drum radius (CUBE²'s with the assumed drum removed): refused with an
  // actionable message, unless a fallback.
  RobotSpec spec = loadRobot("cube2").spec();
  for (Cable& c : spec.cables) c.winch.drum_radius = 0;
  const RobotModel noDrum(spec);
  try {
    DriveMap c(noDrum);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("drum_radius"), std::string::npos) << e.what();
  }
  DriveMapOptions o;
  o.drum_radius_if_unknown = 0.01;
  EXPECT_NO_THROW(DriveMap(noDrum, o));
  EXPECT_NO_THROW(DriveMap(loadRobot("cube2")));
}

TEST(ControlForceControl, TensionsAreTheCrpmClosedFormAndTorquesFollow) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  ForceController fc(m, d, section57(SaturationMode::ScaleAboutBase));
  KinematicsData k(m);
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose x = test::randomPose(m, rng, 0.8);
    const Wrench F =
        planarForceWrench(m.motion(), Vec2(30.0 * std::cos(trial), 20.0 * std::sin(trial)));
    ForceCommand c;
    const ForceControlStatus st = fc.cycle(x, m.homeBlocks(), F, 0.0, c);
    ASSERT_TRUE(st == ForceControlStatus::Ok || st == ForceControlStatus::Scaled) << toString(st);
    ASSERT_EQ(inverseKinematics(m, x, k, kStructure), KinematicsStatus::Ok);
    TensionResult ref;  // thesis (5.44)-(5.45), f_max ignored as in the thesis
    crpmClosedFormTensions(k.A, F, fc.fMin(), CableVector::Constant(3, 1e9), ref);
    ASSERT_TRUE(ref.ok());
    EXPECT_LT((c.f_ideal - ref.f).norm(), 1e-9 * ref.f.norm()) << trial;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.torque[i], d.torque(i, c.f[i]), 1e-15);
    if (st == ForceControlStatus::Ok) {
      EXPECT_LT((c.exerted - F).norm(), 1e-9 * (1 + F.norm()));
    }
  }
}

TEST(ControlForceControl, SaturationModesOfSection57) {
  // The wall force at x1 = (-15, 0) mm: 129.9 N along pi / 6; the ideal tensions exceed 100 N.
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  VirtualWall wall;
  FieldOutput fo;
  wall.evaluate(Vec2(-0.015, 0), Vec2::Zero(), fo);
  const Wrench F = planarForceWrench(m.motion(), fo.force);
  ForceCommand none, clamp, scale, base;
  EXPECT_EQ(ForceController(m, d, section57(SaturationMode::None))
                .cycle(at(-0.015, 0), m.homeBlocks(), F, 0, none),
            ForceControlStatus::Exceeded);
  EXPECT_GT(none.f.maxCoeff(), 100.0);
  EXPECT_LT((none.exerted - F).norm(), 1e-9 * F.norm());
  EXPECT_EQ(ForceController(m, d, section57(SaturationMode::Clamp))
                .cycle(at(-0.015, 0), m.homeBlocks(), F, 0, clamp),
            ForceControlStatus::Clamped);
  EXPECT_EQ(ForceController(m, d, section57(SaturationMode::Scale))
                .cycle(at(-0.015, 0), m.homeBlocks(), F, 0, scale),
            ForceControlStatus::Scaled);
  EXPECT_EQ(ForceController(m, d, section57(SaturationMode::ScaleAboutBase))
                .cycle(at(-0.015, 0), m.homeBlocks(), F, 0, base),
            ForceControlStatus::Scaled);
  const double phi = std::numbers::pi / 6;
  // Uncontrolled saturation (F_sat): smaller and turned away from pi / 6 (Fig. 5.18, top).
  EXPECT_NEAR(clamp.f.maxCoeff(), 100.0, 1e-12);
  EXPECT_LT(clamp.exerted.norm(), F.norm());
  EXPECT_GT(std::abs(angleOf(clamp.exerted) - phi), 0.01);
  // Scaling: the direction is kept exactly, the most stressed cable at f_max (Fig. 5.18, bottom).
  for (const ForceCommand* c : {&scale, &base}) {
    EXPECT_NEAR(angleOf(c->exerted), phi, 1e-12);
    EXPECT_NEAR(c->f.maxCoeff(), 100.0, 1e-9);
    EXPECT_LT(c->exerted.norm(), F.norm());
    EXPECT_GT(c->exerted.norm(), clamp.exerted.norm() * 0.95);
  }
  EXPECT_NEAR(scale.exerted.norm(), scale.scale * F.norm(), 1e-9);  // f' = s f: F' = s F
  EXPECT_LT(scale.f.minCoeff(), 5.0);        // the thesis' pure scaling drops below f_min ...
  EXPECT_GE(base.f.minCoeff(), 5.0 - 1e-9);  // ... scaling about the base tensions does not
}

TEST(ControlForceControl, GravityCompensationOnTheTiltedTable) {
  // Thesis (5.46): F_par = m g sin(delta) in the plane; the cables supply it, so with no field
  // force the exerted wrench is m g sin(delta) along +y (the table tilts about x, Rx(-delta) g).
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  ForceController fc(m, d, section57(SaturationMode::ScaleAboutBase));
  for (const double deg : {0.0, 10.0, 35.0, 60.0}) {
    const double delta = deg * std::numbers::pi / 180;
    ForceCommand c;
    ASSERT_EQ(fc.cycle(at(0.02, -0.03), m.homeBlocks(), Wrench::Zero(2), delta, c),
              ForceControlStatus::Ok);
    EXPECT_NEAR(c.exerted[0], 0.0, 1e-9);
    EXPECT_NEAR(c.exerted[1], 0.5 * 9.81 * std::sin(delta), 1e-9) << deg;
    Wrench g;
    gravityCompensation(m, at(0.02, -0.03), delta, g);
    EXPECT_NEAR(g[1], 0.5 * 9.81 * std::sin(delta), 1e-12);
  }
  // Without compensation the field force alone is exerted.
  ForceControlOptions o = section57(SaturationMode::ScaleAboutBase);
  o.gravity_compensation = false;
  ForceCommand c;
  ForceController(m, d, o).cycle(at(0, 0), m.homeBlocks(), Wrench::Zero(2), 0.5, c);
  EXPECT_LT(c.exerted.norm(), 1e-9);
}

TEST(ControlForceControl, PositionModeSetPointGivesTheTension) {
  // The lower motor of Sophia-3 is position controlled: its set-point is the rest length that
  // stretches cable + spring to the current length under the commanded tension (5.27)-(5.28).
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  ForceController fc(m, d, section57(SaturationMode::ScaleAboutBase));
  ForceCommand c;
  const Pose x = at(0.03, 0.04);
  ASSERT_EQ(fc.cycle(x, m.homeBlocks(), planarForceWrench(m.motion(), Vec2(5, -8)), 0, c),
            ForceControlStatus::Ok);
  KinematicsData k(m);
  inverseKinematics(m, x, k, kLengthsOnly);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(totalLength(m.cable(i), d.restLength(i, c.motor_angle[i]), c.f[i]), k.length[i],
                1e-12);
}

TEST(ControlForceControl, BadInputsGiveDefinedOutputs) {
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  ForceController fc(m, d, section57(SaturationMode::ScaleAboutBase));
  ForceCommand c;
  EXPECT_EQ(fc.cycle(at(std::nan(""), 0), m.homeBlocks(), Wrench::Zero(2), 0, c),
            ForceControlStatus::NonFinite);
  EXPECT_EQ(c.f, fc.fMin());
  EXPECT_TRUE(c.torque.allFinite());
  EXPECT_EQ(fc.cycle(at(0, 0), m.homeBlocks(), Wrench::Zero(3), 0, c),
            ForceControlStatus::WrongSize);
  ForceControlOptions o;
  o.f_max = CableVector::Constant(2, 10.0);
  EXPECT_THROW(ForceController(m, d, o), Error);
}

TEST(ControlForceControl, PoseEstimatorLagsTheTensionsOfTheCompensation) {
  // tau df/dt = f_cmd - f sampled every period: after a step from f1 to f2 the lengths are
  // stretched by f2 + (f1 - f2) exp(-k T / tau) after k more calls; reset() restarts the lag.
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  PoseEstimatorOptions o;
  o.tension_time_constant = 0.02;
  o.period = 1e-3;
  PoseEstimator est(m, d, o);
  const CableVector q = CableVector::Zero(3);
  const CableVector f1 = CableVector::Constant(3, 10.0),
                    f2 = (CableVector(3) << 90, 50, 20).finished();
  Pose x;
  est.estimate(q, f1, m.homeBlocks(), x);  // the first call takes f1 as it is
  for (int k = 1; k <= 25; ++k) {
    est.estimate(q, f2, m.homeBlocks(), x);
    const double w = std::exp(-k * o.period / o.tension_time_constant);
    for (int i = 0; i < 3; ++i) {
      const double f = f2[i] + (f1[i] - f2[i]) * w;
      EXPECT_NEAR(est.lengths()[i], totalLength(m.cable(i), d.restLength(i, q[i]), f), 1e-12)
          << k << " " << i;
    }
  }
  est.reset(m.home());
  est.estimate(q, f1, m.homeBlocks(), x);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(est.lengths()[i], totalLength(m.cable(i), d.restLength(i, q[i]), f1[i]), 1e-12);
  o.tension_time_constant = -1;
  EXPECT_THROW(PoseEstimator(m, d, o), Error);
}

// Extrapolated warm starts (2 x_k - x_{k-1}): along CUBE^2's end-effector moving at constant
// speed, the same poses (within the solve's tolerance) in fewer Levenberg-Marquardt iterations.
TEST(ControlForceControl, PoseEstimatorExtrapolatedWarmStartTakesFewerIterations) {
  const RobotModel m = loadRobot("cube2");
  const DriveMap d(m);
  PoseEstimatorOptions o;
  o.elongation_compensation = false;
  o.forward.residual_tolerance = 1e-9;
  PoseEstimator plain(m, d, o);
  o.extrapolate = true;
  PoseEstimator ahead(m, d, o);
  KinematicsData kin(m);
  const int n = m.numCables();
  long itPlain = 0, itAhead = 0;
  Pose xp, xa;
  for (int k = 0; k < 300; ++k) {
    Pose x = m.home();
    x[0] += 0.05 * k * 1e-3;  // 50 mm/s sampled at 1 kHz
    x[2] -= 0.02 * k * 1e-3;
    ASSERT_EQ(inverseKinematics(m, x, m.homeBlocks(), kin, kStructure), KinematicsStatus::Ok);
    CableVector q(n);
    for (int i = 0; i < n; ++i)
      q[i] = d.motorAngle(i, cableRestLength(m.cable(i), kin.length[i], 0));
    plain.estimate(q, CableVector(), m.homeBlocks(), xp);
    ahead.estimate(q, CableVector(), m.homeBlocks(), xa);
    itPlain += plain.result().iterations;
    itAhead += ahead.result().iterations;
    EXPECT_LT((xa.head(3) - x.head(3)).norm(), 1e-6) << k;
    EXPECT_LT((xp.head(3) - x.head(3)).norm(), 1e-6) << k;
  }
  EXPECT_LT(itAhead, itPlain);
  std::printf("LM iterations over 300 samples: %ld from the last pose, %ld extrapolated\n", itPlain,
              itAhead);
}

TEST(ControlForceControl, PoseEstimatorCompensatesElongation) {
  // Rest lengths from motor angles, stretched by the tensions (5.21), (5.27): forward kinematics
  // recovers the pose; without compensation the error is the stretch (5 % at 100 N of EA 1960 N).
  const RobotModel m = loadRobot("sophia3");
  const DriveMap d(m);
  const Pose x = at(-0.03, 0.05);
  KinematicsData k(m);
  inverseKinematics(m, x, k, kLengthsOnly);
  const CableVector f = (CableVector(3) << 60.0, 20.0, 30.0).finished();
  CableVector q(3);
  for (int i = 0; i < 3; ++i)
    q[i] = d.motorAngle(i, cableRestLength(m.cable(i), k.length[i], f[i]));
  // Both methods stretch the whole rest length from the exit's reference (docs/kinematics.md,
  // "Which part of a cable stretches"), as totalLength and the simulator do.
  for (const PoseEstimatorMethod method :
       {PoseEstimatorMethod::LevenbergMarquardt, PoseEstimatorMethod::Involute}) {
    const CableVector& qm = q;
    PoseEstimatorOptions o;
    o.method = method;
    PoseEstimator est(m, d, o);
    est.reset(m.home());
    Pose got;
    const ForwardStatus st = est.estimate(qm, f, m.homeBlocks(), got);
    EXPECT_TRUE(st == ForwardStatus::Converged) << toString(st);
    EXPECT_LT((got - x).norm(), 1e-8) << static_cast<int>(method);
    o.elongation_compensation = false;
    PoseEstimator raw(m, d, o);
    raw.estimate(qm, f, m.homeBlocks(), got);
    EXPECT_GT((got - x).norm(), 5e-3);
  }
  PoseEstimatorOptions o;
  o.method = PoseEstimatorMethod::Involute;
  EXPECT_THROW(PoseEstimator(loadRobot("ennaiem"), DriveMap(loadRobot("ennaiem")), o), Error);
}
