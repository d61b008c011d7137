// Platform dynamics checked against an independent model: the platform replaced by six point
// masses with the same mass, centre of mass and inertia, whose equations of motion (d'Alembert's
// principle in the pose coordinates, equal to Lagrange's equations) are formed by finite
// differences of the point positions alone. Also Ennaiem (5) written out, and thesis (5.46).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "cablekit/dynamics/platform.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

/// Six point masses (body-frame offsets from the platform origin) reproducing m, com and I_G:
/// the second moment about G is C = tr(I_G)/2 I - I_G; masses m/6 at G +- sqrt(3 c_j / m) q_j
/// along its eigenvectors q_j reproduce C and so I_G.
struct PointCloud {
  std::vector<Vec3> offsets;
  double mass_each = 0;
};

PointCloud pointCloud(const Platform& p) {
  const Mat3 C = 0.5 * p.inertia.trace() * Mat3::Identity() - p.inertia;
  Eigen::SelfAdjointEigenSolver<Mat3> es(C);
  PointCloud pc;
  pc.mass_each = p.mass / 6;
  for (int j = 0; j < 3; ++j) {
    const double a = std::sqrt(std::max(0.0, 3 * es.eigenvalues()[j] / p.mass));
    pc.offsets.push_back(p.com + a * es.eigenvectors().col(j));
    pc.offsets.push_back(p.com - a * es.eigenvectors().col(j));
  }
  return pc;
}

/// A random platform: mass, com and a physically valid inertia (C positive semi-definite).
/// Axisymmetric with no spin inertia (a rod along body z, com on it) when rod is set.
Platform randomPlatform(std::mt19937_64& rng, bool rod) {
  std::uniform_real_distribution<double> u(-1, 1);
  Platform p;
  p.mass = 0.3 + 1.5 * (u(rng) + 1) / 2;
  if (rod) {
    const double a2 = 0.01 * (1.5 + u(rng));
    p.com = Vec3(0, 0, 0.05 * u(rng));
    p.inertia = p.mass * a2 * Vec3(1, 1, 0).asDiagonal();
    return p;
  }
  p.com = 0.05 * Vec3(u(rng), u(rng), u(rng));
  const Mat3 Q = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
  const Vec3 c(0.002 * (1.2 + u(rng)), 0.002 * (1.2 + u(rng)), 0.002 * (1.2 + u(rng)));
  const Mat3 C = Q * c.asDiagonal() * Q.transpose();
  p.inertia = C.trace() * Mat3::Identity() - C;
  return p;
}

RobotModel withPlatform(const std::string& robot, const Platform& p, double tilt = 0.0) {
  RobotSpec s = loadRobot(robot).spec();
  s.platform = p;
  s.plane_tilt = tilt;
  if (s.gravity.isZero()) s.gravity = Vec3(0, 0, -9.81);
  return RobotModel(s);
}

/// World position of a body point at pose q.
Vec3 pointAt(const RobotModel& r, const Pose& q, const Vec3& body) {
  Vec3 p = Vec3::Zero();
  const int t = translationDof(r.motion());
  p.head(t) = q.head(t);
  return p + rotationMatrix(r.motion(), q) * body;
}

/// Point-mass generalised mass matrix, velocity term and gravity force in pose coordinates.
struct PointMassDynamics {
  Eigen::MatrixXd Mq;
  Eigen::VectorXd hq, Qg;
  double kinetic = 0, potential = 0;
};

PointMassDynamics pointMassDynamics(const RobotModel& r, const PointCloud& pc, const Pose& q,
                                    const Pose& qd, const Vec3& g) {
  const int d = r.dof();
  PointMassDynamics out;
  out.Mq = Eigen::MatrixXd::Zero(d, d);
  out.hq = Eigen::VectorXd::Zero(d);
  out.Qg = Eigen::VectorXd::Zero(d);
  const double h = 1e-6, e = 1e-4;
  for (const Vec3& b : pc.offsets) {
    Eigen::MatrixXd Jk(3, d);
    for (int k = 0; k < d; ++k) {
      Pose qp = q, qm = q;
      qp[k] += h, qm[k] -= h;
      Jk.col(k) = (pointAt(r, qp, b) - pointAt(r, qm, b)) / (2 * h);
    }
    // Acceleration of the point at zero pose acceleration: the second derivative along qd.
    const Pose qp = q + e * qd, qm = q - e * qd;
    const Vec3 acc = (pointAt(r, qp, b) - 2 * pointAt(r, q, b) + pointAt(r, qm, b)) / (e * e);
    out.Mq += pc.mass_each * Jk.transpose() * Jk;
    out.hq += pc.mass_each * Jk.transpose() * acc;
    out.Qg += pc.mass_each * Jk.transpose() * g;
    out.kinetic += 0.5 * pc.mass_each * (Jk * qd).squaredNorm();
    out.potential -= pc.mass_each * g.dot(pointAt(r, q, b));
  }
  return out;
}

Eigen::MatrixXd poseRateMatrix(const RobotModel& r, const Pose& q) {
  DofMatrix S;
  poseRateMap(r.motion(), q, S);
  return S;
}

}  // namespace

TEST(DynamicsPlatform, MatchesPointMassModelForEveryPattern) {
  struct Case {
    std::string robot;
    bool rod;
  };
  const std::string fixtures = std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/";
  const std::vector<Case> cases = {{"sophia3", false},
                                   {"ennaiem", false},
                                   {fixtures + "point3.yaml", false},
                                   {fixtures + "axis6.yaml", true},
                                   {"cube2", false},
                                   {fixtures + "spatial8.yaml", false}};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Case& cs : cases) {
    for (int trial = 0; trial < 20; ++trial) {
      const Platform pl = randomPlatform(rng, cs.rod);
      const RobotModel r = withPlatform(cs.robot, pl, 0.5 * u(rng));
      const int d = r.dof();
      SCOPED_TRACE(r.name() + " trial " + std::to_string(trial));
      const Pose q = test::randomPose(r, rng, 0.8);
      Pose qd(d), qdd(d);
      for (int k = 0; k < d; ++k) qd[k] = 0.5 * u(rng), qdd[k] = 2 * u(rng);
      for (int k = translationDof(r.motion()); k < d; ++k) qd[k] *= 4;  // a few rad/s
      const Vec3 g = r.effectiveGravity();

      KinematicsData kin(r);
      kin.rotation = rotationMatrix(r.motion(), q);
      Twist xi;
      ASSERT_EQ(twistFromPoseRate(r.motion(), q, qd, xi), DynamicsStatus::Ok);
      PlatformTerms t;
      ASSERT_EQ(platformTerms(r, kin, xi, g, t), DynamicsStatus::Ok);

      const PointCloud pc = pointCloud(pl);
      const PointMassDynamics ref = pointMassDynamics(r, pc, q, qd, g);
      const Eigen::MatrixXd S = poseRateMatrix(r, q);
      const double e = 1e-6;
      const Eigen::VectorXd Sdot_qd =
          (poseRateMatrix(r, q + e * qd) - poseRateMatrix(r, q - e * qd)) / (2 * e) * qd;

      const double scaleM = ref.Mq.norm();
      EXPECT_LT((S.transpose() * t.M * S - ref.Mq).norm(), 1e-7 * scaleM);
      const Eigen::VectorXd h = S.transpose() * (t.M * Sdot_qd + t.c);
      EXPECT_LT((h - ref.hq).norm(), 1e-5 * (1 + ref.hq.norm())) << h.transpose() << "\n"
                                                                 << ref.hq.transpose();
      EXPECT_LT((S.transpose() * t.gravity - ref.Qg).norm(), 1e-7 * (1 + ref.Qg.norm()));
      EXPECT_NEAR(kineticEnergy(r, kin, xi), ref.kinetic, 1e-8 * (1 + ref.kinetic));
      EXPECT_NEAR(gravityPotential(r, q, g), ref.potential, 1e-10);

      // Inverse dynamics: S^T w = M_q q'' + h_q - Q_g - S^T w_ext, with a = S q'' + S' q'.
      Wrench w_ext(d);
      for (int k = 0; k < d; ++k) w_ext[k] = u(rng);
      const Twist a = S * qdd + Sdot_qd;
      Twist a_exact;
      ASSERT_EQ(twistRateFromPoseAcceleration(r.motion(), q, qd, qdd, a_exact), DynamicsStatus::Ok);
      EXPECT_LT((a_exact - a).norm(), 1e-7 * (1 + a.norm()));
      Wrench w;
      ASSERT_EQ(inverseDynamics(r, kin, xi, a, g, w_ext, w), DynamicsStatus::Ok);
      const Eigen::VectorXd lhs = S.transpose() * w;
      const Eigen::VectorXd rhs = ref.Mq * qdd + ref.hq - ref.Qg - S.transpose() * w_ext;
      EXPECT_LT((lhs - rhs).norm(), 1e-5 * (1 + rhs.norm()));
      Twist a2;
      ASSERT_EQ(forwardDynamics(r, kin, xi, w, g, w_ext, a2), DynamicsStatus::Ok);
      EXPECT_LT((a2 - a).norm(), 1e-9 * (1 + a.norm()));
    }
  }
}

TEST(DynamicsPlatform, EnnaiemEquationFiveWrittenOut) {
  // Ennaiem (5) with the centre of mass at the origin: M = diag(m I, R I_p R^T),
  // C xi = [0; w x (R I_p R^T w)].
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Platform pl = randomPlatform(rng, false);
  pl.com.setZero();
  const RobotModel r = withPlatform("cube2", pl);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose q = test::randomPose(r, rng);
    Twist xi(6);
    for (int k = 0; k < 6; ++k) xi[k] = 3 * u(rng);
    KinematicsData kin(r);
    ASSERT_EQ(inverseKinematics(r, q, kin), KinematicsStatus::Ok);
    PlatformTerms t;
    ASSERT_EQ(platformTerms(r, kin, xi, Vec3(0, 0, -9.81), t), DynamicsStatus::Ok);
    const Mat3 R = rotationMatrix(r.motion(), q);
    const Mat3 Iw = R * pl.inertia * R.transpose();
    Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
    M.topLeftCorner<3, 3>() = pl.mass * Mat3::Identity();
    M.bottomRightCorner<3, 3>() = Iw;
    const Vec3 w = xi.tail<3>();
    Eigen::Matrix<double, 6, 1> C = Eigen::Matrix<double, 6, 1>::Zero();
    C.tail<3>() = w.cross(Iw * w);
    EXPECT_LT((t.M - M).norm(), 1e-12);
    EXPECT_LT((t.c - C).norm(), 1e-12 * (1 + C.norm()));
    EXPECT_LT((t.gravity.head<3>() - pl.mass * Vec3(0, 0, -9.81)).norm(), 1e-12);
    EXPECT_LT(t.gravity.tail<3>().norm(), 1e-12);
  }
}

TEST(DynamicsPlatform, GravityOnTiltedTableIsThesis546) {
  // thesis (5.46): on a table tilted by delta the in-plane weight is m g sin(delta); the table
  // turns about the frame x axis, so the weight points along -y (down the slope).
  for (const double deg : {0.0, 10.0, 30.0, 60.0}) {
    const double delta = deg * std::numbers::pi / 180;
    RobotSpec s = loadRobot("sophia3").spec();
    s.plane_tilt = delta;
    const RobotModel r(s);
    const Vec3 g = tiltedGravity(r, delta);
    EXPECT_LT((g - r.effectiveGravity()).norm(), 1e-15);
    Wrench w;
    gravityWrench(r, Mat3::Identity(), g, w);
    ASSERT_EQ(w.size(), 2);
    const double m = r.platform().mass;
    EXPECT_NEAR(w[0], 0.0, 1e-14);
    EXPECT_NEAR(w[1], -m * 9.81 * std::sin(delta), 1e-12);
  }
  // A planar rigid platform with its centre of mass off the origin also feels the moment of the
  // in-plane weight: M_z = (R com x m g)_z.
  Platform pl;
  pl.mass = 0.8, pl.com = Vec3(0.03, -0.02, 0.01), pl.inertia = Vec3(1e-3, 1e-3, 2e-3).asDiagonal();
  const double delta = 0.4, theta = 0.3;
  const RobotModel r = withPlatform("ennaiem", pl, delta);
  const Mat3 R = Eigen::AngleAxisd(theta, Vec3::UnitZ()).toRotationMatrix();
  Wrench w;
  gravityWrench(r, R, r.effectiveGravity(), w);
  const double gy = -9.81 * std::sin(delta);  // in-plane gravity
  const Vec3 c = R * pl.com;
  EXPECT_NEAR(w[0], 0.0, 1e-14);
  EXPECT_NEAR(w[1], pl.mass * gy, 1e-12);
  EXPECT_NEAR(w[2], c.x() * pl.mass * gy, 1e-12);
}

TEST(DynamicsPlatform, PoseRatesAndTwistsInvertEachOther) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const MotionPattern m :
       {MotionPattern::PlanarPoint, MotionPattern::PlanarRigid, MotionPattern::SpatialPoint,
        MotionPattern::SpatialAxis, MotionPattern::SpatialRigid}) {
    for (int trial = 0; trial < 100; ++trial) {
      Pose x(dof(m)), xd(dof(m));
      for (int k = 0; k < dof(m); ++k) x[k] = 1.4 * u(rng), xd[k] = u(rng);
      Twist xi;
      Pose back;
      ASSERT_EQ(twistFromPoseRate(m, x, xd, xi), DynamicsStatus::Ok);
      ASSERT_EQ(poseRateFromTwist(m, x, xi, back), DynamicsStatus::Ok);
      EXPECT_LT((back - xd).norm(), 1e-12);
    }
  }
  Pose x = Pose::Zero(6), xi = Pose::Ones(6), xd;
  x[4] = std::numbers::pi / 2;
  EXPECT_EQ(poseRateFromTwist(MotionPattern::SpatialRigid, x, xi, xd), DynamicsStatus::Singular);
  EXPECT_EQ(poseRateFromTwist(MotionPattern::SpatialRigid, Pose::Zero(3), xi, xd),
            DynamicsStatus::WrongSize);
  const RobotModel r = loadRobot("cube2");
  KinematicsData kin(r);
  Wrench w;
  EXPECT_EQ(inverseDynamics(r, kin, Pose::Zero(6), Pose::Zero(5), Vec3::Zero(), Pose::Zero(6), w),
            DynamicsStatus::WrongSize);
  EXPECT_EQ(w.size(), 6);
  EXPECT_EQ(w.norm(), 0.0);
}

TEST(DynamicsPlatform, LagrangeEquationsOfTheKineticEnergy) {
  // d/dt dT/dq' - dT/dq + dV/dq = S^T w with T = kineticEnergy, V = gravityPotential, taken by
  // finite differences along q(t) = q + q' t + q'' t^2 / 2; the library's side is
  // S^T (M a + c - w_gravity) = S^T inverseDynamics(w_ext = 0).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::string fixtures = std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/";
  const std::vector<std::pair<std::string, bool>> cases = {
      {"ennaiem", false}, {"cube2", false}, {fixtures + "axis6.yaml", true}};
  for (const auto& [robot, rod] : cases) {
    for (int trial = 0; trial < 10; ++trial) {
      const RobotModel r = withPlatform(robot, randomPlatform(rng, rod), 0.3);
      const int d = r.dof();
      const MotionPattern m = r.motion();
      SCOPED_TRACE(r.name() + " trial " + std::to_string(trial));
      const Pose q0 = test::randomPose(r, rng, 0.8);
      Pose qd0(d), qdd(d);
      for (int k = 0; k < d; ++k) qd0[k] = 2 * u(rng), qdd[k] = 3 * u(rng);
      const Vec3 g = r.effectiveGravity();
      KinematicsData kin(r);
      // T(q, q'): the library's kinetic energy at the twist of the pose rate.
      auto T = [&](const Pose& q, const Pose& qd) {
        kin.rotation = rotationMatrix(m, q);
        Twist xi;
        twistFromPoseRate(m, q, qd, xi);
        return kineticEnergy(r, kin, xi);
      };
      // dT/dq'_k, exact by central differences because T is quadratic in q'.
      auto dTdqd = [&](const Pose& q, const Pose& qd) {
        Eigen::VectorXd out(d);
        for (int k = 0; k < d; ++k) {
          Pose p = qd, n = qd;
          p[k] += 1, n[k] -= 1;
          out[k] = (T(q, p) - T(q, n)) / 2;
        }
        return out;
      };
      const double tau = 1e-4, h = 1e-6;
      auto qAt = [&](double t) -> Pose { return q0 + qd0 * t + 0.5 * qdd * t * t; };
      auto qdAt = [&](double t) -> Pose { return qd0 + qdd * t; };
      const Eigen::VectorXd ddt =
          (dTdqd(qAt(tau), qdAt(tau)) - dTdqd(qAt(-tau), qdAt(-tau))) / (2 * tau);
      Eigen::VectorXd dTdq(d), dVdq(d);
      for (int k = 0; k < d; ++k) {
        Pose p = q0, n = q0;
        p[k] += h, n[k] -= h;
        dTdq[k] = (T(p, qd0) - T(n, qd0)) / (2 * h);
        dVdq[k] = (gravityPotential(r, p, g) - gravityPotential(r, n, g)) / (2 * h);
      }
      const Eigen::VectorXd lagrange = ddt - dTdq + dVdq;

      kin.rotation = rotationMatrix(m, q0);
      Twist xi, a;
      ASSERT_EQ(twistFromPoseRate(m, q0, qd0, xi), DynamicsStatus::Ok);
      ASSERT_EQ(twistRateFromPoseAcceleration(m, q0, qd0, qdd, a), DynamicsStatus::Ok);
      Wrench w;
      ASSERT_EQ(inverseDynamics(r, kin, xi, a, g, Wrench::Zero(d), w), DynamicsStatus::Ok);
      const Eigen::VectorXd lib = poseRateMatrix(r, q0).transpose() * w;
      EXPECT_LT((lib - lagrange).norm(), 1e-5 * (1 + lagrange.norm())) << lib.transpose() << "\n"
                                                                       << lagrange.transpose();
    }
  }
}

TEST(DynamicsPlatform, PointMassClosedForm) {
  // 2T and 3T: M = m I, no velocity term, gravity m g (in-plane part for the planar table).
  const std::string fixtures = std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/";
  for (const std::string& robot : {std::string("sophia3"), fixtures + "point3.yaml"}) {
    Platform pl;
    pl.mass = 0.7;
    const RobotModel r = withPlatform(robot, pl, 0.25);
    const int d = r.dof();
    KinematicsData kin(r);
    ASSERT_EQ(inverseKinematics(r, r.home(), kin), KinematicsStatus::Ok);
    Twist xi(d), a(d);
    Wrench w_ext(d);
    for (int k = 0; k < d; ++k) xi[k] = 0.3 * (k + 1), a[k] = 1.0 - k, w_ext[k] = 0.1 * k;
    const Vec3 g = r.effectiveGravity();
    Wrench weight(d);  // m g in the pattern's force coordinates
    for (int k = 0; k < d; ++k) weight[k] = 0.7 * g[k];
    PlatformTerms t;
    ASSERT_EQ(platformTerms(r, kin, xi, g, t), DynamicsStatus::Ok);
    EXPECT_LT((t.M - 0.7 * DofMatrix::Identity(d, d)).norm(), 1e-15);
    EXPECT_EQ(t.c.norm(), 0.0);
    EXPECT_LT((t.gravity - weight).norm(), 1e-15);
    Wrench w;
    ASSERT_EQ(inverseDynamics(r, kin, xi, a, g, w_ext, w), DynamicsStatus::Ok);
    EXPECT_LT((w - (0.7 * a - weight - w_ext)).norm(), 1e-14);
    EXPECT_NEAR(kineticEnergy(r, kin, xi), 0.5 * 0.7 * xi.squaredNorm(), 1e-15);
  }
  // At rest on Sophia-3's tilted table the cables must hold the weight's in-plane part
  // m g sin(delta) up the slope, thesis (5.46).
  RobotSpec s = loadRobot("sophia3").spec();
  s.plane_tilt = 0.2;
  const RobotModel r(s);
  KinematicsData kin(r);
  ASSERT_EQ(inverseKinematics(r, r.home(), kin), KinematicsStatus::Ok);
  Wrench w;
  ASSERT_EQ(inverseDynamics(r, kin, Twist::Zero(2), Twist::Zero(2), r.effectiveGravity(),
                            Wrench::Zero(2), w),
            DynamicsStatus::Ok);
  EXPECT_NEAR(w[0], 0.0, 1e-14);
  EXPECT_NEAR(w[1], r.platform().mass * 9.81 * std::sin(0.2), 1e-12);
}

TEST(DynamicsPlatform, PlanarRigidBodyClosedForm) {
  // 1R2T with the centre of mass at r = R(theta) c from the reference point:
  // M = [m, 0, -m r_y; 0, m, m r_x; -m r_y, m r_x, I_zz + m |r|^2], c = -m w^2 [r_x; r_y; 0].
  // A compound pendulum (reference point held, v = 0) on the tilted table then needs the moment
  // (I_zz + m |r|^2) theta'' - (r x m g)_z.
  Platform pl;
  pl.mass = 0.6, pl.com = Vec3(0.04, 0.01, 0.0), pl.inertia = Vec3(2e-4, 3e-4, 5e-4).asDiagonal();
  const RobotModel r = withPlatform("ennaiem", pl, 0.35);
  const Vec3 g = r.effectiveGravity();
  for (const double theta : {-1.0, 0.0, 0.4, 2.5}) {
    const double c = std::cos(theta), s = std::sin(theta);
    const double rx = c * 0.04 - s * 0.01, ry = s * 0.04 + c * 0.01;
    const double m = 0.6, izz = 5e-4, omega = 1.7, alpha = -0.8;
    Pose q(3);
    q << 0.0, 0.0, theta;
    KinematicsData kin(r);
    kin.rotation = rotationMatrix(r.motion(), q);
    Twist xi(3);
    xi << 0.2, -0.1, omega;
    PlatformTerms t;
    ASSERT_EQ(platformTerms(r, kin, xi, g, t), DynamicsStatus::Ok);
    Eigen::Matrix3d M;
    M << m, 0, -m * ry, 0, m, m * rx, -m * ry, m * rx, izz + m * (rx * rx + ry * ry);
    EXPECT_LT((t.M - M).norm(), 1e-15);
    EXPECT_LT((t.c - Eigen::Vector3d(-m * omega * omega * rx, -m * omega * omega * ry, 0)).norm(),
              1e-14);
    Twist pend(3), a(3);
    pend << 0, 0, omega;
    a << 0, 0, alpha;
    Wrench w;
    ASSERT_EQ(inverseDynamics(r, kin, pend, a, g, Wrench::Zero(3), w), DynamicsStatus::Ok);
    EXPECT_NEAR(w[2], (izz + m * (rx * rx + ry * ry)) * alpha - (rx * m * g.y() - ry * m * g.x()),
                1e-14);
    // The pivot force: m times the com acceleration minus the weight's in-plane part.
    EXPECT_NEAR(w[0], m * (-alpha * ry - omega * omega * rx) - m * g.x(), 1e-14);
    EXPECT_NEAR(w[1], m * (alpha * rx - omega * omega * ry) - m * g.y(), 1e-14);
  }
}

namespace {

/// State of a free platform: pose coordinates and twist.
struct FreeState {
  Pose q;
  Twist xi;
};

/// Rates of the free platform (no cables): q' from the twist, xi' by forwardDynamics.
FreeState freeRates(const RobotModel& r, const FreeState& s, const Vec3& g) {
  FreeState out;
  KinematicsData kin(r);
  kin.rotation = rotationMatrix(r.motion(), s.q);
  EXPECT_EQ(poseRateFromTwist(r.motion(), s.q, s.xi, out.q), DynamicsStatus::Ok);
  EXPECT_EQ(forwardDynamics(r, kin, s.xi, Wrench::Zero(r.dof()), g, Wrench::Zero(r.dof()), out.xi),
            DynamicsStatus::Ok);
  return out;
}

/// One classical Runge-Kutta step.
FreeState rk4(const RobotModel& r, const FreeState& s, const Vec3& g, double h) {
  auto add = [](const FreeState& a, const FreeState& b, double k) {
    return FreeState{a.q + k * b.q, a.xi + k * b.xi};
  };
  const FreeState k1 = freeRates(r, s, g);
  const FreeState k2 = freeRates(r, add(s, k1, h / 2), g);
  const FreeState k3 = freeRates(r, add(s, k2, h / 2), g);
  const FreeState k4 = freeRates(r, add(s, k3, h), g);
  return FreeState{s.q + h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q),
                   s.xi + h / 6 * (k1.xi + 2 * k2.xi + 2 * k3.xi + k4.xi)};
}

}  // namespace

TEST(DynamicsPlatform, FreeRigidBodyConservesEnergyAndMomentum) {
  // A tumbling platform integrated by RK4 through forwardDynamics: T + V constant, the angular
  // momentum about the centre of mass I_w w constant (gravity acts at the centre of mass), and
  // the centre of mass velocity v + w x r growing by g t. None of this is built into the
  // equations, which are about the offset reference point.
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  const std::string fixtures = std::string(CABLEKIT_TEST_DATA_DIR) + "/robots/";
  const std::vector<std::pair<std::string, bool>> cases = {
      {"cube2", false}, {"ennaiem", false}, {fixtures + "axis6.yaml", true}};
  for (const auto& [robot, rod] : cases) {
    for (int trial = 0; trial < 3; ++trial) {
      const RobotModel r = withPlatform(robot, randomPlatform(rng, rod), 0.4);
      const MotionPattern m = r.motion();
      const int d = r.dof(), nt = translationDof(m);
      SCOPED_TRACE(r.name() + " trial " + std::to_string(trial));
      const Vec3 g = r.effectiveGravity();
      FreeState s{Pose::Zero(d), Twist(d)};
      for (int k = 0; k < d; ++k) s.xi[k] = k < nt ? 0.3 * u(rng) : 4 * u(rng);

      auto energy = [&](const FreeState& x) {
        KinematicsData kin(r);
        kin.rotation = rotationMatrix(m, x.q);
        return kineticEnergy(r, kin, x.xi) + gravityPotential(r, x.q, g);
      };
      // Centre-of-mass velocity and angular momentum about it, in the frame.
      auto momenta = [&](const FreeState& x, Vec3& vG, Vec3& HG) {
        const Mat3 R = rotationMatrix(m, x.q);
        Vec3 v = Vec3::Zero(), w = Vec3::Zero();
        v.head(nt) = x.xi.head(nt);
        if (m == MotionPattern::PlanarRigid) w.z() = x.xi[2];
        if (m == MotionPattern::SpatialAxis) w = x.xi[3] * R.col(0) + x.xi[4] * R.col(1);
        if (m == MotionPattern::SpatialRigid) w = x.xi.tail<3>();
        vG = v + w.cross(R * r.platform().com);
        HG = R * r.platform().inertia * R.transpose() * w;
      };
      const double E0 = energy(s);
      Vec3 vG0, HG0;
      momenta(s, vG0, HG0);
      const double h = 1e-4, T_end = 0.5;
      const int steps = static_cast<int>(std::lround(T_end / h));
      double worst = 0;
      for (int i = 0; i < steps; ++i) {
        s = rk4(r, s, g, h);
        worst = std::max(worst, std::abs(energy(s) - E0));
      }
      const double scale = 1 + std::abs(E0);
      EXPECT_LT(worst, 1e-9 * scale);
      Vec3 vG, HG;
      momenta(s, vG, HG);
      Vec3 expected_vG = vG0 + g * T_end;
      if (isPlanar(m)) expected_vG.z() = 0;  // the table holds the platform in its plane
      EXPECT_LT((vG - expected_vG).norm(), 1e-9);
      if (m != MotionPattern::PlanarRigid) {
        EXPECT_LT((HG - HG0).norm(), 1e-9 * (1 + HG0.norm()));
      } else {
        EXPECT_NEAR(HG.z(), HG0.z(), 1e-12);
      }
      // The motion was not trivial: the orientation changed by a sizeable angle.
      EXPECT_GT(s.q.tail(d - nt).norm(), 0.1);
    }
  }
}
