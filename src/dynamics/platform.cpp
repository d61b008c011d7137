// Rigid-platform dynamics in twist coordinates (docs/dynamics.md).
#include "cablekit/dynamics/platform.hpp"

#include <cmath>

#include "cablekit/indices/indices.hpp"

namespace cablekit {

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

/// The full twist (v, w) of a pattern twist: xi_6 = E xi with E the pattern's twist basis
/// (2R3T: w = w1 x_b + w2 y_b, the free spin about z_b not simulated; see docs/dynamics.md).
Vec6 expandTwist(MotionPattern m, const Mat3& R, const Twist& xi) noexcept {
  Vec6 t = Vec6::Zero();
  switch (m) {
    case MotionPattern::PlanarPoint:
      t.head<2>() = xi.head<2>();
      break;
    case MotionPattern::PlanarRigid:
      t.head<2>() = xi.head<2>();
      t[5] = xi[2];
      break;
    case MotionPattern::SpatialPoint:
      t.head<3>() = xi.head<3>();
      break;
    case MotionPattern::SpatialAxis:
      t.head<3>() = xi.head<3>();
      t.tail<3>() = xi[3] * R.col(0) + xi[4] * R.col(1);
      break;
    case MotionPattern::SpatialRigid:
      t = xi.head<6>();
      break;
  }
  return t;
}

/// E^T w_6: the pattern's rows of a full wrench (force, moment about the reference point).
void reduceWrench(MotionPattern m, const Mat3& R, const Vec6& w6, Wrench& w) noexcept {
  w.resize(dof(m));
  switch (m) {
    case MotionPattern::PlanarPoint:
      w = w6.head<2>();
      break;
    case MotionPattern::PlanarRigid:
      w << w6[0], w6[1], w6[5];
      break;
    case MotionPattern::SpatialPoint:
      w = w6.head<3>();
      break;
    case MotionPattern::SpatialAxis:
      w << w6[0], w6[1], w6[2], R.col(0).dot(w6.tail<3>()), R.col(1).dot(w6.tail<3>());
      break;
    case MotionPattern::SpatialRigid:
      w = w6;
      break;
  }
}

bool hasRotation(MotionPattern m) noexcept {
  return m == MotionPattern::PlanarRigid || m == MotionPattern::SpatialAxis ||
         m == MotionPattern::SpatialRigid;
}

}  // namespace

const char* toString(DynamicsStatus s) {
  switch (s) {
    case DynamicsStatus::Ok:
      return "ok";
    case DynamicsStatus::WrongSize:
      return "wrong size";
    case DynamicsStatus::NonFinite:
      return "non-finite input";
    case DynamicsStatus::Singular:
      return "singular";
  }
  return "unknown";
}

Vec3 tiltedGravity(const RobotModel& model, double tilt) noexcept {
  // thesis (5.46): the table turns by tilt about x; in its frame gravity is Rx(-tilt) g, whose
  // in-plane part has magnitude g sin(tilt) for g along -z.
  return Eigen::AngleAxisd(-tilt, Vec3::UnitX()).toRotationMatrix() * model.gravity();
}

DynamicsStatus twistFromPoseRate(MotionPattern m, const Pose& x, const Pose& xdot,
                                 Twist& xi) noexcept {
  const int d = dof(m);
  xi.setZero(d);
  if (x.size() != d || xdot.size() != d) return DynamicsStatus::WrongSize;
  if (!x.allFinite() || !xdot.allFinite()) return DynamicsStatus::NonFinite;
  if (m == MotionPattern::SpatialAxis || m == MotionPattern::SpatialRigid) {
    DofMatrix S;
    poseRateMap(m, x, S);
    xi.noalias() = S * xdot;
  } else {
    xi = xdot;
  }
  return DynamicsStatus::Ok;
}

DynamicsStatus poseRateFromTwist(MotionPattern m, const Pose& x, const Twist& xi,
                                 Pose& xdot) noexcept {
  const int d = dof(m);
  xdot.setZero(d);
  if (x.size() != d || xi.size() != d) return DynamicsStatus::WrongSize;
  if (!x.allFinite() || !xi.allFinite()) return DynamicsStatus::NonFinite;
  xdot = xi;
  if (m == MotionPattern::SpatialAxis) {
    // (w.x_b, w.y_b) = (cos(beta) alpha', beta') (poseRateMap).
    const double cb = std::cos(x[4]);
    if (std::abs(cb) < 1e-12) return xdot.setZero(d), DynamicsStatus::Singular;
    xdot[3] = xi[3] / cb;
  } else if (m == MotionPattern::SpatialRigid) {
    // Inverse of w = [cy cp, -sy, 0; sy cp, cy, 0; -sp, 0, 1] (roll', pitch', yaw').
    const double cp = std::cos(x[4]), sp = std::sin(x[4]), cy = std::cos(x[5]), sy = std::sin(x[5]);
    if (std::abs(cp) < 1e-12) return xdot.setZero(d), DynamicsStatus::Singular;
    const double roll = (cy * xi[3] + sy * xi[4]) / cp;
    xdot[3] = roll;
    xdot[4] = -sy * xi[3] + cy * xi[4];
    xdot[5] = xi[5] + sp * roll;
  }
  return DynamicsStatus::Ok;
}

DynamicsStatus twistRateFromPoseAcceleration(MotionPattern m, const Pose& x, const Pose& xdot,
                                             const Pose& xddot, Twist& a) noexcept {
  const int d = dof(m);
  a.setZero(d);
  if (x.size() != d || xdot.size() != d || xddot.size() != d) return DynamicsStatus::WrongSize;
  if (!x.allFinite() || !xdot.allFinite() || !xddot.allFinite()) return DynamicsStatus::NonFinite;
  if (m == MotionPattern::SpatialAxis) {
    // d/dt (cos(beta) alpha') = cos(beta) alpha'' - sin(beta) beta' alpha'.
    a = xddot;
    a[3] = std::cos(x[4]) * xddot[3] - std::sin(x[4]) * xdot[4] * xdot[3];
  } else if (m == MotionPattern::SpatialRigid) {
    DofMatrix S;
    poseRateMap(m, x, S);
    a.noalias() = S * xddot;
    // S' x' from the entries of poseRateMap differentiated along (pitch', yaw').
    const double cp = std::cos(x[4]), sp = std::sin(x[4]), cy = std::cos(x[5]), sy = std::sin(x[5]);
    const double rd = xdot[3], pd = xdot[4], yd = xdot[5];
    a[3] += (-sy * yd * cp - cy * sp * pd) * rd - cy * yd * pd;
    a[4] += (cy * yd * cp - sy * sp * pd) * rd - sy * yd * pd;
    a[5] += -cp * pd * rd;
  } else {
    a = xddot;
  }
  return DynamicsStatus::Ok;
}

void coriolisTerm(const RobotModel& model, const Mat3& R, const Twist& xi, Wrench& c) noexcept {
  const MotionPattern m = model.motion();
  c.setZero(dof(m));
  if (!hasRotation(m) || xi.size() != dof(m)) return;
  // Newton-Euler about the reference point p with r = R com (docs/dynamics.md):
  //   F = m v' - m [r]x w' + m w x (w x r),
  //   M_p = (I_w - m [r]x^2) w' + m [r]x v' + w x I_w w + r x (m w x (w x r)).
  // Reducing to the pattern by E^T adds E^T M_6 E' xi. E is constant except for 2R3T, whose
  // axes x_b, y_b of R = Rx(alpha) Ry(beta) turn with w + s z_b, s = alpha' sin(beta) =
  // w1 tan(beta): E' xi = [0; s z_b x w] = [0; s (w1 y_b - w2 x_b)] (docs/dynamics.md).
  const Platform& p = model.platform();
  const Vec6 t = expandTwist(m, R, xi);
  const Vec3 w = t.tail<3>();
  const Vec3 r = R * p.com;
  const Vec3 centrifugal = p.mass * w.cross(w.cross(r));
  const Vec3 Iw = R * (p.inertia * (R.transpose() * w));
  Vec6 c6;
  c6.head<3>() = centrifugal;
  c6.tail<3>() = w.cross(Iw) + r.cross(centrifugal);
  if (m == MotionPattern::SpatialAxis && std::abs(R(0, 0)) > 1e-12) {
    const double s = xi[3] * R(0, 2) / R(0, 0);  // R(0,2) = sin(beta), R(0,0) = cos(beta)
    const Vec3 d = s * (xi[3] * R.col(1) - xi[4] * R.col(0));
    const Vec3 Id = R * (p.inertia * (R.transpose() * d));
    c6.head<3>() -= p.mass * r.cross(d);                // M_6 [0; d], force rows
    c6.tail<3>() += Id - p.mass * r.cross(r.cross(d));  // moment rows
  }
  reduceWrench(m, R, c6, c);
}

void gravityWrench(const RobotModel& model, const Mat3& R, const Vec3& g, Wrench& w) noexcept {
  const Platform& p = model.platform();
  const Vec3 F = p.mass * g;
  Vec6 w6;
  w6.head<3>() = F;
  w6.tail<3>() = (R * p.com).cross(F);
  reduceWrench(model.motion(), R, w6, w);
}

DynamicsStatus platformTerms(const RobotModel& model, const KinematicsData& kin, const Twist& xi,
                             const Vec3& gravity, PlatformTerms& out) noexcept {
  const int d = model.dof();
  if (xi.size() != d) {
    out.M.setZero(d, d), out.c.setZero(d), out.gravity.setZero(d);
    return DynamicsStatus::WrongSize;
  }
  if (!xi.allFinite() || !gravity.allFinite() || !kin.rotation.allFinite()) {
    out.M.setZero(d, d), out.c.setZero(d), out.gravity.setZero(d);
    return DynamicsStatus::NonFinite;
  }
  platformMassMatrix(model, kin, out.M);  // thesis (2.19), general form
  coriolisTerm(model, kin.rotation, xi, out.c);
  gravityWrench(model, kin.rotation, gravity, out.gravity);
  return DynamicsStatus::Ok;
}

DynamicsStatus inverseDynamics(const RobotModel& model, const KinematicsData& kin, const Twist& xi,
                               const Twist& a, const Vec3& gravity, const Wrench& w_external,
                               Wrench& w_cables) noexcept {
  const int d = model.dof();
  w_cables.setZero(d);
  if (a.size() != d || w_external.size() != d) return DynamicsStatus::WrongSize;
  if (!a.allFinite() || !w_external.allFinite()) return DynamicsStatus::NonFinite;
  PlatformTerms t;
  const DynamicsStatus st = platformTerms(model, kin, xi, gravity, t);
  if (st != DynamicsStatus::Ok) return st;
  w_cables.noalias() = t.M * a;  // Ennaiem (5): J^T T = M a + C - f_g - F_ext
  w_cables += t.c - t.gravity - w_external;
  return DynamicsStatus::Ok;
}

namespace {

/// forwardDynamics for 2T and 1R2T in closed form (the simulator's hot path): with r = R com in
/// the plane, M = [m, 0, -m r_y; 0, m, m r_x; -m r_y, m r_x, I_zz + m |r|^2] and
/// c = -m w^2 (r_x, r_y, 0) (thesis (2.19) with an offset centre of mass; docs/dynamics.md);
/// 2T: M = m I, c = 0. Same results as the general path (tests/test_dynamics_platform.cpp).
DynamicsStatus planarForwardDynamics(const RobotModel& model, const KinematicsData& kin,
                                     const Twist& xi, const Wrench& w_cables, const Vec3& gravity,
                                     const Wrench& w_external, Twist& a) noexcept {
  const int d = model.dof();
  if (xi.size() != d) return DynamicsStatus::WrongSize;
  if (!xi.allFinite() || !gravity.allFinite() || !kin.rotation.allFinite())
    return DynamicsStatus::NonFinite;
  const Platform& p = model.platform();
  if (!(p.mass > 0)) return DynamicsStatus::Singular;
  Wrench g;
  gravityWrench(model, kin.rotation, gravity, g);
  if (d == 2) {
    a = (w_cables + g + w_external) / p.mass;
    return DynamicsStatus::Ok;
  }
  const Vec3 r = kin.rotation * p.com;
  const double m = p.mass, w2 = xi[2] * xi[2];
  Mat3 M;
  M << m, 0, -m * r.y(), 0, m, m * r.x(), -m * r.y(), m * r.x(),
      p.inertia(2, 2) + m * (r.x() * r.x() + r.y() * r.y());
  const Vec3 rhs =
      Vec3(w_cables[0] + g[0] + w_external[0] + m * w2 * r.x(),
           w_cables[1] + g[1] + w_external[1] + m * w2 * r.y(), w_cables[2] + g[2] + w_external[2]);
  const Eigen::LLT<Mat3> llt(M);
  if (llt.info() != Eigen::Success) return DynamicsStatus::Singular;
  const Vec3 sol = llt.solve(rhs);
  a = sol;
  return DynamicsStatus::Ok;
}

}  // namespace

DynamicsStatus forwardDynamics(const RobotModel& model, const KinematicsData& kin, const Twist& xi,
                               const Wrench& w_cables, const Vec3& gravity,
                               const Wrench& w_external, Twist& a) noexcept {
  const int d = model.dof();
  a.setZero(d);
  if (w_cables.size() != d || w_external.size() != d) return DynamicsStatus::WrongSize;
  if (!w_cables.allFinite() || !w_external.allFinite()) return DynamicsStatus::NonFinite;
  if (isPlanar(model.motion()))
    return planarForwardDynamics(model, kin, xi, w_cables, gravity, w_external, a);
  PlatformTerms t;
  const DynamicsStatus st = platformTerms(model, kin, xi, gravity, t);
  if (st != DynamicsStatus::Ok) return st;
  const Eigen::LLT<DofMatrix> llt(t.M);
  if (llt.info() != Eigen::Success) return DynamicsStatus::Singular;
  a = llt.solve(w_cables + t.gravity + w_external - t.c);
  return DynamicsStatus::Ok;
}

double kineticEnergy(const RobotModel& model, const KinematicsData& kin, const Twist& xi) noexcept {
  if (xi.size() != model.dof()) return 0.0;
  DofMatrix M;
  platformMassMatrix(model, kin, M);
  return 0.5 * xi.dot(M * xi);
}

double gravityPotential(const RobotModel& model, const Pose& x, const Vec3& gravity) noexcept {
  const MotionPattern m = model.motion();
  if (x.size() != dof(m)) return 0.0;
  const Mat3 R = rotationMatrix(m, x);
  Vec3 p = Vec3::Zero();
  p.head(translationDof(m)) = x.head(translationDof(m));
  const Platform& pl = model.platform();
  return -pl.mass * gravity.dot(p + R * pl.com);
}

}  // namespace cablekit
