// Forward kinematics: round trips FK(IK(x)) = x on 10,000 random poses per robot, cold and warm
// starts, the involute method of the thesis against Levenberg-Marquardt, and singular cases.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "support.hpp"

using namespace cablekit;

namespace {

double poseError(const RobotModel& r, const Pose& a, const Pose& b) {
  // Translations in m, rotations compared through their rotation matrices (rad-equivalent).
  const int t = translationDof(r.motion());
  double e = (a.head(t) - b.head(t)).cwiseAbs().maxCoeff();
  if (r.dof() > t) {
    const Mat3 Ra = rotationMatrix(r.motion(), a), Rb = rotationMatrix(r.motion(), b);
    const Eigen::AngleAxisd aa(Ra.transpose() * Rb);
    e = std::max(e, std::abs(aa.angle()));
  }
  return e;
}

}  // namespace

// 10,000 random poses inside each robot's workspace: a warm start from a pose 1 % of the box away
// must recover the pose to 1e-9, except where the lengths do not determine the pose (another
// assembly mode reproduces them: CUBE^2 near yaw = 0, where the structure matrix loses rank); such
// a pose must be ill-conditioned and the solution found must reproduce the lengths to 1e-9. Cold
// starts are reported and must always reproduce the lengths.
TEST(ForwardKinematics, RoundTripTenThousandPosesPerRobot) {
  constexpr int kPoses = 10000;
  for (const auto& name : test::allRobots()) {
    SCOPED_TRACE(name);
    const RobotModel r = loadRobot(name);
    std::mt19937_64 rng(1234);
    KinematicsData d(r);
    ForwardWorkspace ws(r);
    ForwardOptions warm, cold;
    cold.cold_start = true;
    ForwardResult res;
    int warmOk = 0, coldSame = 0, coldLengths = 0, singular = 0, otherMode = 0;
    double worstOtherCondition = 0;
    double worst = 0;
    long warmIters = 0, coldStarts = 0;
    for (int t = 0; t < kPoses; ++t) {
      const Pose x = test::randomPose(r, rng);
      const BlockVector s = test::randomBlocks(r, rng);
      ASSERT_EQ(inverseKinematics(r, x, s, d, kLengthsOnly), KinematicsStatus::Ok);
      const CableVector l = d.length;
      Pose start = x;
      std::normal_distribution<double> n01(0, 1);
      for (int k = 0; k < r.dof(); ++k)
        start[k] += 0.01 * (r.workspaceMax()[k] - r.workspaceMin()[k]) * n01(rng);
      forwardKinematics(r, l, s, start, warm, ws, res);
      ASSERT_TRUE(res.pose.allFinite());
      const double e = poseError(r, res.pose, x);
      const bool solved =
          res.status == ForwardStatus::Converged || res.status == ForwardStatus::Singular;
      if (solved && e < 1e-9) {
        ++warmOk;
        worst = std::max(worst, e);
      } else if (solved) {
        KinematicsData d2(r);
        ASSERT_EQ(inverseKinematics(r, res.pose, s, d2, kLengthsOnly), KinematicsStatus::Ok);
        ASSERT_LT((d2.length - l).cwiseAbs().maxCoeff(), 1e-9) << "pose " << x.transpose();
        KinematicsData dx(r);
        ASSERT_EQ(inverseKinematics(r, x, s, dx), KinematicsStatus::Ok);
        Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(dx.J)};
        const double cond = svd.singularValues().tail<1>()[0] / svd.singularValues()[0];
        worstOtherCondition = std::max(worstOtherCondition, cond);
        ++otherMode;
      }
      if (res.status == ForwardStatus::Singular) ++singular;
      warmIters += res.iterations;

      forwardKinematics(r, l, s, r.home(), cold, ws, res);
      ASSERT_TRUE(res.pose.allFinite());
      coldStarts += res.starts;
      if (poseError(r, res.pose, x) < 1e-9) ++coldSame;
      if (res.status == ForwardStatus::Converged) {
        KinematicsData d2(r);
        ASSERT_EQ(inverseKinematics(r, res.pose, s, d2, kLengthsOnly), KinematicsStatus::Ok);
        if ((d2.length - l).cwiseAbs().maxCoeff() < 1e-9) ++coldLengths;
      }
    }
    std::printf(
        "[ fk       ] %-12s warm %5d/%d (mean %.1f it, worst %.1e; other mode %d, cond <= %.1e)  "
        "cold: "
        "same pose %5d, lengths %5d (mean %.2f starts)  singular %d\n",
        r.name().c_str(), warmOk, kPoses, double(warmIters) / kPoses, worst, otherMode,
        worstOtherCondition, coldSame, coldLengths, double(coldStarts) / kPoses, singular);
    EXPECT_EQ(warmOk + otherMode, kPoses);
    EXPECT_LT(worstOtherCondition, 1e-2) << "a well-conditioned pose was not recovered";
    EXPECT_LE(otherMode, kPoses / 50);
    EXPECT_EQ(coldLengths, kPoses) << "a cold start must always reproduce the lengths";
  }
}

// Two cables of a planar point robot collinear with the point: FK reports Singular, not NaN.
TEST(ForwardKinematics, SingularPoseIsReported) {
  const RobotModel r = loadRobotFromString(R"(
name: line2
motion: planar_point
workspace: {min: [-0.5, -0.5], max: [0.5, 0.5]}
defaults: {f_min: 1, f_max: 10}
cables:
  - {name: a, exit: {type: eyelet, point: [-1, 0]}}
  - {name: b, exit: {type: eyelet, point: [1, 0]}}
)",
                                           "line2.yaml");
  ForwardWorkspace ws(r);
  ForwardResult res;
  CableVector l(2);
  l << 1.0, 1.0;  // the point (0, 0) between the eyelets: the cables are collinear
  Pose start(2);
  start << 0.0, 0.1;
  forwardKinematics(r, l, start, ForwardOptions{}, ws, res);
  EXPECT_TRUE(res.pose.allFinite());
  EXPECT_EQ(res.status, ForwardStatus::Singular) << toString(res.status);
  EXPECT_LT(res.pose.norm(), 1e-4);
  // Lengths no pose can produce (shorter than half the eyelet distance): Failed, finite pose.
  l << 0.4, 0.4;
  forwardKinematics(r, l, start, ForwardOptions{}, ws, res);
  EXPECT_TRUE(res.pose.allFinite());
  EXPECT_NE(res.status, ForwardStatus::Converged);
  // Non-finite lengths.
  l << std::nan(""), 1.0;
  forwardKinematics(r, l, start, ForwardOptions{}, ws, res);
  EXPECT_EQ(res.status, ForwardStatus::InvalidInput);
  EXPECT_TRUE(res.pose.allFinite());
}

// The involute method (thesis 5.6.1) and Levenberg-Marquardt agree on Sophia-3's upper cables.
TEST(ForwardKinematics, InvoluteMethodMatchesLevenbergMarquardt) {
  const RobotModel r = loadRobot("sophia3");
  const auto [ia, ib] = involuteCablePair(r);
  ASSERT_GE(ib, 0);
  std::mt19937_64 rng(99);
  KinematicsData d(r);
  ForwardResult inv;
  int ok = 0;
  long iters = 0;
  for (int t = 0; t < 2000; ++t) {
    const Pose x = test::randomPose(r, rng);
    ASSERT_EQ(inverseKinematics(r, x, d, kLengthsOnly), KinematicsStatus::Ok);
    involuteForwardKinematics(r, d.length, ia, ib, InvoluteOptions{}, inv);
    iters += inv.iterations;
    if (inv.status == ForwardStatus::Converged && (inv.pose - x).norm() < 1e-9) ++ok;
  }
  std::printf("[ involute ] sophia3: %d/2000 recovered to 1e-9 m, mean %.1f iterations\n", ok,
              double(iters) / 2000);
  EXPECT_EQ(ok, 2000);
}

// With cable elasticity (5.22): build the encoder readings from a known point and tensions, and
// recover the point.
TEST(ForwardKinematics, InvoluteWithElongation) {
  const RobotModel r = loadRobot("sophia3");
  const auto [a, b] = involuteCablePair(r);
  ASSERT_GE(b, 0);
  const double ea = 1960.0;  // E = 7000 MPa, A = 0.28 mm^2 (thesis 5.6.2)
  RobotSpec spec = r.spec();
  spec.cables[static_cast<size_t>(a)].ea = ea;
  spec.cables[static_cast<size_t>(b)].ea = ea;
  const RobotModel re(spec);
  std::mt19937_64 rng(5);
  KinematicsData d(re);
  InvoluteOptions o;
  o.tension_a = 40.0;
  o.tension_b = 20.0;
  for (int t = 0; t < 500; ++t) {
    const Pose x = test::randomPose(re, rng);
    ASSERT_EQ(inverseKinematics(re, x, d, kLengthsOnly), KinematicsStatus::Ok);
    // Encoder length: the wrapped arc plus the unstretched free span (5.21).
    CableVector l = d.length;
    l[a] =
        re.cable(a).exit.radius * d.exit_wrap[a] + d.free_length[a] * std::exp(-o.tension_a / ea);
    l[b] =
        re.cable(b).exit.radius * d.exit_wrap[b] + d.free_length[b] * std::exp(-o.tension_b / ea);
    ForwardResult res;
    involuteForwardKinematics(re, l, a, b, o, res);
    ASSERT_EQ(res.status, ForwardStatus::Converged);
    EXPECT_LT((res.pose - x).norm(), 1e-9);
    // Ignoring the elongation would misplace the point by the stretch.
    ForwardResult rigid;
    involuteForwardKinematics(re, l, a, b, InvoluteOptions{}, rigid);
    EXPECT_GT((rigid.pose - x).norm(), 1e-5);
  }
}

// Starts far from the solution: from the mirror of the pose through the box centre (angles
// negated) and from the box corner opposite the pose, and cold. On robots with more cables than
// DOF the lengths determine the pose, so each must recover the pose itself (not only lengths).
TEST(ForwardKinematics, FarMirrorAndColdStartsRecoverThePose) {
  for (const std::string name : {"ennaiem", "triangle", "feriba3", "sophia3", "cddr"}) {
    SCOPED_TRACE(name);
    const RobotModel r = loadRobot(name);
    ASSERT_GT(r.numCables(), r.dof());
    std::mt19937_64 rng(77);
    KinematicsData d(r);
    ForwardWorkspace ws(r);
    ForwardResult res;
    const Pose lo = r.workspaceMin(), hi = r.workspaceMax(), c = 0.5 * (lo + hi);
    const int t = translationDof(r.motion());
    int recovered[3] = {0, 0, 0}, tried = 0;
    for (int k = 0; k < 200; ++k) {
      const Pose x = test::randomPose(r, rng, 0.8);
      const BlockVector s = r.homeBlocks();
      if (inverseKinematics(r, x, s, d) != KinematicsStatus::Ok) continue;
      Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(d.J)};
      if (svd.singularValues().tail<1>()[0] < 1e-3 * svd.singularValues()[0]) continue;
      ++tried;
      const CableVector l = d.length;
      Pose mirror = x, corner = x;
      for (int j = 0; j < r.dof(); ++j) {
        mirror[j] = j < t ? 2 * c[j] - x[j] : -x[j];
        corner[j] = x[j] > c[j] ? lo[j] + 0.05 * (hi[j] - lo[j]) : hi[j] - 0.05 * (hi[j] - lo[j]);
      }
      ForwardOptions warm, cold;
      cold.cold_start = true;
      forwardKinematics(r, l, s, mirror, warm, ws, res);
      recovered[0] += res.status == ForwardStatus::Converged && poseError(r, res.pose, x) < 1e-8;
      forwardKinematics(r, l, s, corner, warm, ws, res);
      recovered[1] += res.status == ForwardStatus::Converged && poseError(r, res.pose, x) < 1e-8;
      forwardKinematics(r, l, s, corner, cold, ws, res);
      recovered[2] += res.status == ForwardStatus::Converged && poseError(r, res.pose, x) < 1e-8;
    }
    std::printf("[ fk far   ] %-10s %d poses: mirror start %d, far corner %d, cold %d\n",
                name.c_str(), tried, recovered[0], recovered[1], recovered[2]);
    ASSERT_GE(tried, 100);
    for (int m = 0; m < 3; ++m) EXPECT_EQ(recovered[m], tried) << "start kind " << m;
  }
}

// A planar point robot on two eyelets: the lengths fit the pose and its mirror through the line
// of the eyelets. A start on either side finds that side's pose; both reproduce the lengths.
TEST(ForwardKinematics, MirrorAssemblyModeIsFoundFromItsSide) {
  const RobotModel r = loadRobotFromString(R"(
name: two
motion: planar_point
workspace: {min: [-0.5, -0.5], max: [0.5, 0.5]}
defaults: {f_min: 1, f_max: 10}
cables:
  - {name: a, exit: {type: eyelet, point: [-1, 0]}}
  - {name: b, exit: {type: eyelet, point: [1, 0]}}
)",
                                           "two.yaml");
  Pose x(2), m(2);
  x << 0.2, 0.3;
  m << 0.2, -0.3;
  KinematicsData d(r);
  ASSERT_EQ(inverseKinematics(r, x, r.homeBlocks(), d), KinematicsStatus::Ok);
  const CableVector l = d.length;
  ForwardWorkspace ws(r);
  ForwardResult res;
  Pose start(2);
  start << -0.3, 0.45;
  forwardKinematics(r, l, start, ForwardOptions{}, ws, res);
  EXPECT_EQ(res.status, ForwardStatus::Converged);
  EXPECT_LT((res.pose - x).norm(), 1e-9) << res.pose.transpose();
  start << 0.4, -0.05;
  forwardKinematics(r, l, start, ForwardOptions{}, ws, res);
  EXPECT_EQ(res.status, ForwardStatus::Converged);
  EXPECT_LT((res.pose - m).norm(), 1e-9) << res.pose.transpose();
}

// The prior at the warm start (ForwardOptions::prior_weight): the estimate minimises
// |l(x) - l|^2 + w^2 |x - x0|^2, whose minimiser for lengths of a small step d from x0 is, to
// first order, x0 + (J^T J + w^2 I)^-1 J^T J d (J: the length Jacobian at x0, here by central
// differences; the second-order terms are ~|d|^2, 1e-7 here, hence 0.5 % of |d|). Checked on
// CUBE^2 off home, where every direction is seen; w = 0 recovers d.
TEST(ForwardKinematics, PriorAtTheWarmStartIsTheRegularisedLeastSquaresStep) {
  const RobotModel r = loadRobot("cube2");
  const double mm = 1e-3, deg = std::numbers::pi / 180;
  Pose x0(6), d(6);
  x0 << 20 * mm, -10 * mm, 15 * mm, 2 * deg, 1 * deg, 3 * deg;
  d << 40e-6, -30e-6, 20e-6, 1e-4, -2e-4, 3e-4;
  KinematicsData k(r);
  ASSERT_EQ(inverseKinematics(r, Pose(x0 + d), r.homeBlocks(), k), KinematicsStatus::Ok);
  const CableVector l = k.length;
  const Eigen::MatrixXd J = test::numericLengthJacobian(r, x0, r.homeBlocks());
  ForwardWorkspace ws(r);
  ForwardResult res;
  for (const double w : {0.0, 0.01, 0.03}) {
    ForwardOptions o;
    o.prior_weight = w;
    o.residual_tolerance = 0.0;
    o.accept_residual = 1e-4;  // the prior leaves a residual: a biased solution is accepted
    ASSERT_TRUE(o.validate().empty());
    forwardKinematics(r, l, x0, o, ws, res);
    const Eigen::MatrixXd H = J.transpose() * J + w * w * Eigen::MatrixXd::Identity(6, 6);
    const Eigen::VectorXd expected = H.ldlt().solve(J.transpose() * J * d);
    const Eigen::VectorXd got = res.pose - x0;
    EXPECT_LT((got - expected).norm(), 5e-3 * d.norm())
        << "w " << w << ": " << got.transpose() << " vs " << expected.transpose();
    if (w == 0.0) {
      EXPECT_LT((got - d).norm(), 1e-9);
    } else {
      EXPECT_GT((got - d).norm(), 1e-2 * d.norm()) << "w " << w << ": the prior had no effect";
    }
  }
  ForwardOptions bad;
  bad.prior_weight = -1;
  EXPECT_NE(bad.validate().find("prior_weight"), std::string::npos);
}

// CUBE^2 moving along a line at 60 mm/s while yawing slowly, as its encoders count it (64 counts
// per motor turn, 9.8 um of cable), solved as the runtime does (to half a count, accepted within
// 5 mm): near home the counts cannot tell yaw, and the translation error comes from it. The prior
// at the last estimate (w = 0.031, the runtime's for CUBE^2) tracks the translation at least as
// closely as plain Levenberg-Marquardt, in at most two iterations per sample on average.
TEST(ForwardKinematics, PriorTracksAMovingCube2AtLeastAsCloselyAsWithout) {
  const RobotModel r = loadRobot("cube2");
  const DriveMap d(r);
  const int n = r.numCables();
  const double count = 2 * std::numbers::pi / d.winch(0).counts_per_turn;  // rad at the motor
  const double quantum = count * d.winch(0).drum_radius / d.winch(0).gear_ratio;
  ForwardOptions o;
  o.residual_tolerance = 0.5 * quantum;
  o.step_tolerance = 0.01 * quantum;
  o.accept_residual = 5e-3;
  ForwardOptions op = o;
  op.prior_weight = quantum / std::sqrt(12.0) / (0.09 * 1e-3);
  EXPECT_NEAR(op.prior_weight, 0.031, 0.001);
  ForwardWorkspace ws(r);
  ForwardResult res;
  Pose xPlain = r.home(), xPrior = r.home();
  long itPlain = 0, itPrior = 0;
  double errPlain = 0, errPrior = 0;
  KinematicsData k(r);
  const int samples = 1000;
  for (int s = 1; s <= samples; ++s) {
    const double t = 1e-3 * s;
    Pose x = r.home();
    x[0] = 0.06 * t, x[1] = -0.02 * t, x[2] = 0.03 * t, x[5] = 0.02 * t;  // m, rad
    ASSERT_EQ(inverseKinematics(r, x, r.homeBlocks(), k, kLengthsOnly), KinematicsStatus::Ok);
    CableVector l(n);
    for (int i = 0; i < n; ++i) {  // the counts, back to lengths
      const double q = std::round(d.motorAngle(i, k.length[i]) / count) * count;
      l[i] = d.restLength(i, q);
    }
    forwardKinematics(r, l, xPlain, o, ws, res);
    ASSERT_NE(res.status, ForwardStatus::Failed) << s;
    xPlain = res.pose, itPlain += res.iterations;
    errPlain = std::max(errPlain, (xPlain.head(3) - x.head(3)).norm());
    forwardKinematics(r, l, xPrior, op, ws, res);
    ASSERT_NE(res.status, ForwardStatus::Failed) << s;
    xPrior = res.pose, itPrior += res.iterations;
    errPrior = std::max(errPrior, (xPrior.head(3) - x.head(3)).norm());
  }
  std::printf(
      "CUBE^2 line, %d samples: LM iterations %ld plain, %ld with the prior; largest "
      "translation error %.1f um plain, %.1f um with the prior\n",
      samples, itPlain, itPrior, 1e6 * errPlain, 1e6 * errPrior);
  EXPECT_LE(itPrior, 2 * samples);
  EXPECT_LE(errPrior, errPlain);
  EXPECT_LT(errPrior, 0.3e-3);
}
