// Performance indices: dexterity, inertial isotropy, cable stiffness, Ennaiem's criteria.
#include "cablekit/indices/indices.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace cablekit {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Basis E (6 x dof) of the pattern's twist coordinates inside the full (v, omega) world twist;
/// A_pattern = E^T A_6 and M_pattern = E^T M_6 E (wrench rows as in inverse.cpp).
using TwistBasis = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxDof>;
TwistBasis twistBasis(MotionPattern m, const Mat3& R) noexcept {
  TwistBasis E = TwistBasis::Zero(6, dof(m));
  switch (m) {
    case MotionPattern::PlanarPoint:
      E(0, 0) = E(1, 1) = 1;
      break;
    case MotionPattern::PlanarRigid:
      E(0, 0) = E(1, 1) = E(5, 2) = 1;
      break;
    case MotionPattern::SpatialPoint:
      E.topRows<3>().setIdentity();
      break;
    case MotionPattern::SpatialAxis:
      E.block<3, 3>(0, 0).setIdentity();
      E.block<3, 1>(3, 3) = R.col(0);  // moment rows on the body axes x_b, y_b
      E.block<3, 1>(3, 4) = R.col(1);
      break;
    case MotionPattern::SpatialRigid:
      E.setIdentity();
      break;
  }
  return E;
}

Mat3 skew(const Vec3& v) noexcept {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// Smallest over largest eigenvalue of a symmetric matrix (0 for a zero matrix).
/// 2x2 and 3x3 use the closed-form (trigonometric) solver, ~10x faster than the iterative one.
double eigenRatio(const DofMatrix& B) noexcept {
  double lmin = 0, lmax = 0;
  if (B.rows() == 3) {
    Eigen::SelfAdjointEigenSolver<Mat3> es;
    es.computeDirect(Mat3(B), Eigen::EigenvaluesOnly);
    lmin = es.eigenvalues()[0], lmax = es.eigenvalues()[2];
  } else if (B.rows() == 2) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es;
    es.computeDirect(Eigen::Matrix2d(B), Eigen::EigenvaluesOnly);
    lmin = es.eigenvalues()[0], lmax = es.eigenvalues()[1];
  } else {
// GCC 12 reports a maybe-uninitialized read inside Eigen's solver for fixed-capacity matrices
// (a false positive: every coefficient read is written by compute()).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
    Eigen::SelfAdjointEigenSolver<DofMatrix> es;
    es.compute(B, Eigen::EigenvaluesOnly);
    lmin = es.eigenvalues().minCoeff(), lmax = es.eigenvalues().maxCoeff();
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
  }
  if (!(lmax > 0)) return 0.0;
  return std::max(lmin, 0.0) / lmax;
}

/// D = diag(1, .., 1, 1/L, .., 1/L): the scale of row k.
double rowScale(MotionPattern m, int k, double L) noexcept {
  return k < translationDof(m) ? 1.0 : 1.0 / L;
}

bool sizesMatch(const RobotModel& model, const KinematicsData& d) noexcept {
  return d.A.rows() == model.dof() && d.A.cols() == model.numCables();
}

}  // namespace

const char* toString(IndexStatus s) {
  switch (s) {
    case IndexStatus::Ok:
      return "ok";
    case IndexStatus::WrongSize:
      return "wrong size";
    case IndexStatus::BadOption:
      return "bad option";
    case IndexStatus::RigidCable:
      return "rigid cable";
    case IndexStatus::Unsupported:
      return "unsupported";
    case IndexStatus::Kinematics:
      return "kinematics failed";
  }
  return "unknown";
}

// --- Dexterity ---------------------------------------------------------------------------------

double characteristicLength(const RobotModel& model, const KinematicsData& data) noexcept {
  // thesis (2.16): the traces of A_bar A_bar^T = sigma^2 I give sum|a_trans|^2 = t sigma^2 and
  // sum|a_rot|^2 / L^2 = r sigma^2, hence L^2 = t ||A_rot||^2 / (r ||A_trans||^2); planar with
  // |u_i| = 1: L^2 = (2/n) sum c_i^2.
  const int t = translationDof(model.motion()), r = model.dof() - t;
  if (r <= 0 || !sizesMatch(model, data)) return 1.0;
  const double at = data.A.topRows(t).squaredNorm(), ar = data.A.bottomRows(r).squaredNorm();
  if (!(at > 0) || !(ar > 0)) return 1.0;
  return std::sqrt(t * ar / (r * at));
}

double ennaiemCharacteristicLength(double platform_side) noexcept {
  return platform_side / std::sqrt(2.0);  // Ennaiem (10): 2/(c sqrt 2) = 1/L
}

IndexStatus normalizedStructureMatrix(const RobotModel& model, const KinematicsData& data, double L,
                                      StructureMatrix& A_bar) noexcept {
  if (!sizesMatch(model, data)) {
    A_bar.setZero(model.dof(), model.numCables());
    return IndexStatus::WrongSize;
  }
  if (!(L > 0) || !std::isfinite(L)) {
    A_bar.setZero(model.dof(), model.numCables());
    return IndexStatus::BadOption;
  }
  A_bar = data.A;
  for (int k = translationDof(model.motion()); k < model.dof(); ++k) A_bar.row(k) /= L;  // (2.13)
  return IndexStatus::Ok;
}

IndexStatus dexterity(const RobotModel& model, const KinematicsData& data,
                      const DexterityOptions& options, double& value) noexcept {
  value = kNaN;
  const double L = options.characteristic_length > 0 ? options.characteristic_length
                                                     : characteristicLength(model, data);
  StructureMatrix A_bar;
  const IndexStatus st = normalizedStructureMatrix(model, data, L, A_bar);
  if (st != IndexStatus::Ok) return st;
  const DofMatrix B = A_bar * A_bar.transpose();  // (2.14)
  value = std::sqrt(eigenRatio(B));               // sigma = sqrt(eig(A_bar A_bar^T))
  return IndexStatus::Ok;
}

// --- Inertial isotropy -------------------------------------------------------------------------

double reflectedWinchMass(const Cable& cable) noexcept {
  const double r = cable.winch.drum_radius;
  return r > 0 ? cable.winch.inertia / (r * r) : 0.0;  // j = I_p / r_p^2, thesis (2.20)
}

namespace {

void platformMass(const RobotModel& model, const Mat3& R, DofMatrix& M) noexcept {
  // Kinetic energy 1/2 m |v + w x c|^2 + 1/2 w^T I_w w with c = R com: the 6x6 matrix below;
  // thesis (2.19) is its planar, centred case diag(m, m, I_G).
  const Platform& p = model.platform();
  const Vec3 c = R * p.com;
  const Mat3 C = skew(c);
  Eigen::Matrix<double, 6, 6> M6;
  M6.topLeftCorner<3, 3>() = p.mass * Mat3::Identity();
  M6.topRightCorner<3, 3>() = -p.mass * C;
  M6.bottomLeftCorner<3, 3>() = p.mass * C;
  M6.bottomRightCorner<3, 3>() = R * p.inertia * R.transpose() - p.mass * C * C;
  const TwistBasis E = twistBasis(model.motion(), R);
  M = E.transpose() * M6 * E;
}

}  // namespace

void platformMassMatrix(const RobotModel& model, const KinematicsData& data,
                        DofMatrix& M) noexcept {
  platformMass(model, data.rotation, M);
}

void cartesianMassMatrix(const RobotModel& model, const KinematicsData& data,
                         DofMatrix& Lambda) noexcept {
  platformMassMatrix(model, data, Lambda);
  if (!sizesMatch(model, data)) return;
  CableVector j(model.numCables());
  for (int i = 0; i < model.numCables(); ++i) j[i] = reflectedWinchMass(model.cable(i));
  Lambda.noalias() += data.A * j.asDiagonal() * data.A.transpose();  // thesis (2.20): + j A A^T
}

double inertialCharacteristicLength(const RobotModel& model, const KinematicsData& data) noexcept {
  // thesis (2.24) from the traces of (2.22)-(2.23): t sigma = tr M_trans + sum j |a_trans|^2,
  // r sigma L^2 = tr M_rot + sum j |a_rot|^2. Planar: L^2 = (m rho^2 + j sum c^2) / (m + j n/2).
  const int t = translationDof(model.motion()), r = model.dof() - t;
  if (r <= 0 || !sizesMatch(model, data)) return 1.0;
  DofMatrix M;
  platformMassMatrix(model, data, M);
  double trans = M.topLeftCorner(t, t).trace(), rot = M.bottomRightCorner(r, r).trace();
  for (int i = 0; i < model.numCables(); ++i) {
    const double j = reflectedWinchMass(model.cable(i));
    trans += j * data.A.col(i).head(t).squaredNorm();
    rot += j * data.A.col(i).tail(r).squaredNorm();
  }
  if (!(trans > 0) || !(rot > 0)) return 1.0;
  return std::sqrt(t * rot / (r * trans));
}

double inertialCharacteristicLength(const RobotModel& model, double L_A) noexcept {
  // thesis (2.25): substitute sum j c_i^2 = j (n/2) L_A^2 (2.16) into (2.24); generalised with
  // sum |u_i|^2 = n split over t translations and L_A^2 = t sum|a_rot|^2 / (r n).
  const int t = translationDof(model.motion()), r = model.dof() - t, n = model.numCables();
  if (r <= 0 || n == 0) return 1.0;
  DofMatrix M;
  platformMass(model, Mat3::Identity(), M);
  double j = 0;
  for (int i = 0; i < n; ++i) j += reflectedWinchMass(model.cable(i));
  j /= n;
  const double num = M.bottomRightCorner(r, r).trace() / r + j * n * L_A * L_A / t;
  const double den = M.topLeftCorner(t, t).trace() / t + j * n / t;
  return den > 0 && num > 0 ? std::sqrt(num / den) : 1.0;
}

IndexStatus normalizedMassMatrix(const RobotModel& model, const KinematicsData& data, double L,
                                 DofMatrix& Lambda_bar) noexcept {
  if (!sizesMatch(model, data)) {
    Lambda_bar.setZero(model.dof(), model.dof());
    return IndexStatus::WrongSize;
  }
  if (!(L > 0) || !std::isfinite(L)) {
    Lambda_bar.setZero(model.dof(), model.dof());
    return IndexStatus::BadOption;
  }
  cartesianMassMatrix(model, data, Lambda_bar);
  const MotionPattern m = model.motion();
  for (int a = 0; a < model.dof(); ++a)  // (2.21): D Lambda D
    for (int b = 0; b < model.dof(); ++b) Lambda_bar(a, b) *= rowScale(m, a, L) * rowScale(m, b, L);
  return IndexStatus::Ok;
}

IndexStatus inertialIsotropy(const RobotModel& model, const KinematicsData& data,
                             const InertiaOptions& options, double& value) noexcept {
  value = kNaN;
  const double L = options.characteristic_length > 0 ? options.characteristic_length
                                                     : inertialCharacteristicLength(model, data);
  DofMatrix Lb;
  const IndexStatus st = normalizedMassMatrix(model, data, L, Lb);
  if (st != IndexStatus::Ok) return st;
  value = eigenRatio(Lb);  // Lambda_bar is symmetric positive definite
  return IndexStatus::Ok;
}

// --- Stiffness ---------------------------------------------------------------------------------

IndexStatus cableStiffnesses(const RobotModel& model, const KinematicsData& data,
                             const StiffnessOptions& options, CableVector& k) noexcept {
  const int n = model.numCables();
  k.setZero(n);
  if (data.length.size() != n) return IndexStatus::WrongSize;
  if (options.uniform_stiffness > 0) {
    if (!std::isfinite(options.uniform_stiffness)) return IndexStatus::BadOption;
    k.setConstant(options.uniform_stiffness);
    return IndexStatus::Ok;
  }
  for (int i = 0; i < n; ++i) {
    const Cable& c = model.cable(i);
    // Springs in series: compliances add, 1/k = l/EA + 1/k_s.
    double compliance = 0;
    bool elastic = false;
    if (c.ea > 0) compliance += data.length[i] / c.ea, elastic = true;
    if (c.spring && c.spring->stiffness > 0)
      compliance += 1.0 / c.spring->stiffness, elastic = true;
    if (!elastic || !(compliance > 0)) {
      k.setZero(n);
      return IndexStatus::RigidCable;
    }
    k[i] = 1.0 / compliance;
  }
  return IndexStatus::Ok;
}

namespace {

/// K_g for every cable (see the header for the formula); Unsupported where it does not apply.
IndexStatus geometricStiffness(const RobotModel& model, const Pose& x, const KinematicsData& d,
                               const CableVector& f, DofMatrix& Kg) noexcept {
  const MotionPattern m = model.motion();
  if (m == MotionPattern::SpatialAxis) return IndexStatus::Unsupported;
  Vec3 p = Vec3::Zero();
  p.head(translationDof(m)) = x.head(translationDof(m));
  Eigen::Matrix<double, 6, 6> K6 = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 0; i < model.numCables(); ++i) {
    const Cable& c = model.cable(i);
    const bool exitOk = c.exit.type == FrameExit::Type::Eyelet ||
                        (c.exit.type == FrameExit::Type::Pulley && isPlanar(m));
    if (!exitOk || c.attachment.type != Attachment::Type::Point) return IndexStatus::Unsupported;
    const Vec3 u = d.unit_vectors.col(i);
    const Vec3 r = d.attach_point.col(i) - p;
    const double L = d.free_length[i];
    const Mat3 P = Mat3::Identity() - u * u.transpose();
    const Mat3 Rx = skew(r);
    const double g = f[i] / L;
    // d u = -P d a / L with d a = d p + d phi x r; d M also gets (d phi x r) x f u.
    K6.topLeftCorner<3, 3>() += g * P;
    K6.topRightCorner<3, 3>() += g * P * Rx.transpose();
    K6.bottomLeftCorner<3, 3>() += g * Rx * P;
    K6.bottomRightCorner<3, 3>() += g * Rx * P * Rx.transpose() - f[i] * skew(u) * Rx;
  }
  const TwistBasis E = twistBasis(m, d.rotation);
  Kg = E.transpose() * K6 * E;
  return IndexStatus::Ok;
}

void normalizeDof(MotionPattern m, double L, DofMatrix& K) noexcept {
  if (!(L > 0)) return;
  for (int a = 0; a < K.rows(); ++a)
    for (int b = 0; b < K.cols(); ++b) K(a, b) *= rowScale(m, a, L) * rowScale(m, b, L);
}

IndexStatus stiffnessImpl(const RobotModel& model, const Pose* x, const KinematicsData& data,
                          const CableVector* tensions, const StiffnessOptions& options,
                          DofMatrix& K) noexcept {
  K.setZero(model.dof(), model.dof());
  if (!sizesMatch(model, data)) return IndexStatus::WrongSize;
  if (options.geometric && (tensions == nullptr || x == nullptr)) return IndexStatus::BadOption;
  if (options.geometric && (tensions->size() != model.numCables() || x->size() != model.dof()))
    return IndexStatus::WrongSize;
  CableVector k;
  const IndexStatus st = cableStiffnesses(model, data, options, k);
  if (st != IndexStatus::Ok) return st;
  K.noalias() = data.A * k.asDiagonal() * data.A.transpose();  // K_e = A diag(k) A^T
  if (options.geometric) {
    DofMatrix Kg;
    const IndexStatus sg = geometricStiffness(model, *x, data, *tensions, Kg);
    if (sg != IndexStatus::Ok) {
      K.setZero(model.dof(), model.dof());
      return sg;
    }
    K += Kg;
  }
  normalizeDof(model.motion(), options.characteristic_length, K);
  return IndexStatus::Ok;
}

}  // namespace

IndexStatus stiffnessMatrix(const RobotModel& model, const Pose& x, const KinematicsData& data,
                            const CableVector& tensions, const StiffnessOptions& options,
                            DofMatrix& K) noexcept {
  return stiffnessImpl(model, &x, data, &tensions, options, K);
}

IndexStatus stiffnessMatrix(const RobotModel& model, const KinematicsData& data,
                            const StiffnessOptions& options, DofMatrix& K) noexcept {
  return stiffnessImpl(model, nullptr, data, nullptr, options, K);
}

IndexStatus stiffnessRatio(const RobotModel& model, const KinematicsData& data,
                           const StiffnessOptions& options, double& value) noexcept {
  value = kNaN;
  DofMatrix K;
  const IndexStatus st = stiffnessMatrix(model, data, options, K);
  if (st != IndexStatus::Ok) return st;
  const DofMatrix Ks = 0.5 * (K + K.transpose());
  value = eigenRatio(Ks);  // Ennaiem (12)
  return IndexStatus::Ok;
}

// --- Ennaiem's criteria ------------------------------------------------------------------------

double cablePlatformAngles(const RobotModel& model, const KinematicsData& data,
                           const PlatformEdges& edges, CableVector& alpha) noexcept {
  const int n = model.numCables();
  alpha.setConstant(n, kNaN);
  if (edges.cols() != n || data.unit_vectors.cols() != n) return kNaN;
  double smallest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const Vec3 mw = data.rotation * edges.col(i);
    const double len = mw.norm();
    if (!(len > 0)) return kNaN;
    const double c = std::clamp(data.unit_vectors.col(i).dot(mw) / len, -1.0, 1.0);
    alpha[i] = std::acos(c);  // Ennaiem (9)
    smallest = std::min(smallest, alpha[i]);
  }
  return smallest;
}

double smallestCablePlatformAngle(const RobotModel& m, const KinematicsData& k) noexcept {
  if (!isPlanar(m.motion())) return kNaN;
  // Distinct attachments (at most kMaxCables), then their convex hull (monotone chain, ccw).
  std::array<std::array<double, 2>, kMaxCables> pts;
  size_t np = 0;
  auto dist = [](const std::array<double, 2>& a, double x, double y) {
    return std::hypot(a[0] - x, a[1] - y);
  };
  for (const Cable& c : m.cables()) {
    const double x = c.attachment.point.x(), y = c.attachment.point.y();
    bool seen = false;
    for (size_t q = 0; q < np; ++q) seen = seen || dist(pts[q], x, y) < 1e-9;
    if (!seen) pts[np++] = {x, y};
  }
  if (np < 3) return kNaN;
  std::sort(
      pts.begin(), pts.begin() + static_cast<std::ptrdiff_t>(np),
      [](const auto& a, const auto& b) { return a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]); });
  std::array<std::array<double, 2>, 2 * kMaxCables> h;
  size_t n = 0;
  auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  for (size_t i = 0; i < np; ++i) {
    while (n >= 2 && cross(h[n - 2], h[n - 1], pts[i]) <= 0) --n;
    h[n++] = pts[i];
  }
  for (size_t i = np - 1, t = n + 1; i-- > 0;) {
    while (n >= t && cross(h[n - 2], h[n - 1], pts[i]) <= 0) --n;
    h[n++] = pts[i];
  }
  const size_t hn = n - 1;
  double best = std::numbers::pi;
  for (int i = 0; i < m.numCables(); ++i) {
    const double px = m.cable(i).attachment.point.x(), py = m.cable(i).attachment.point.y();
    for (size_t v = 0; v < hn; ++v) {
      if (dist(h[v], px, py) > 1e-9) continue;
      for (const auto& q : {h[(v + 1) % hn], h[(v + hn - 1) % hn]}) {
        const Vec3 e = k.rotation * Vec3(q[0] - px, q[1] - py, 0).normalized();
        const double c = std::clamp(k.unit_vectors.col(i).dot(e), -1.0, 1.0);
        best = std::min(best, std::acos(c));  // Ennaiem (9)
      }
    }
  }
  return best;
}

double tensionCriterion(const Eigen::Ref<const Eigen::MatrixXd>& T) noexcept {
  if (T.rows() == 0 || T.cols() == 0) return kNaN;
  double sum = 0;
  for (Eigen::Index i = 0; i < T.rows(); ++i)  // Ennaiem (11)
    sum += T.row(i).mean() / T.row(i).maxCoeff();
  return sum / static_cast<double>(T.rows());
}

IndexStatus ennaiemCriteria(const RobotModel& model, std::span<const Pose> poses,
                            const Eigen::Ref<const Eigen::MatrixXd>& tensions,
                            const PlatformEdges* edges, const EnnaiemOptions& options,
                            KinematicsData& scratch, EnnaiemCriteria& out) noexcept {
  out = EnnaiemCriteria{};
  out.c1 = out.c2 = out.c3 = out.min_angle = kNaN;
  if (!(options.platform_side > 0) || !std::isfinite(options.platform_side))
    return IndexStatus::BadOption;
  if (poses.empty()) return IndexStatus::WrongSize;
  if (tensions.cols() > 0 && tensions.rows() != model.numCables()) return IndexStatus::WrongSize;
  if (edges != nullptr && edges->cols() != model.numCables()) return IndexStatus::WrongSize;
  const double L = ennaiemCharacteristicLength(options.platform_side);
  StiffnessOptions so = options.stiffness;
  so.geometric = false;
  if (!(so.characteristic_length > 0)) so.characteristic_length = L;
  const DexterityOptions dx{L};
  double sumK = 0, sumJ = 0, minAngle = std::numeric_limits<double>::infinity();
  CableVector alpha;
  for (size_t j = 0; j < poses.size(); ++j) {
    const int jj = static_cast<int>(j);
    if (inverseKinematics(model, poses[j], scratch, kStructure) != KinematicsStatus::Ok) {
      out.failed_pose = jj;
      return IndexStatus::Kinematics;
    }
    double rk = 0, rj = 0;
    IndexStatus st = stiffnessRatio(model, scratch, so, rk);
    if (st == IndexStatus::Ok) st = dexterity(model, scratch, dx, rj);  // J_h = -A_bar^T
    if (st != IndexStatus::Ok) {
      out.failed_pose = jj;
      return st;
    }
    sumK += rk, sumJ += rj;
    if (edges != nullptr)
      minAngle = std::min(minAngle, cablePlatformAngles(model, scratch, *edges, alpha));
  }
  const double N = static_cast<double>(poses.size());
  out.c1 = tensionCriterion(tensions);
  out.c2 = 1.0 - sumK / N;  // (12)
  out.c3 = 1.0 - sumJ / N;  // (13)
  if (edges != nullptr) out.min_angle = minAngle;
  return IndexStatus::Ok;
}

}  // namespace cablekit
