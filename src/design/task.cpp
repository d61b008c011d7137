// Task-based design evaluation (include/cablekit/design/task.hpp; docs/task-design.md).
#include "cablekit/design/task.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "../indices/eigen_batch.hpp"
#include "cablekit/error.hpp"
#include "cablekit/indices/indices.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/statics/tension_distribution.hpp"

namespace cablekit {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Signed cable-platform angle of Ennaiem (9) in the plane: acos(u . m / |m|), negative when
/// `signedAngle` and u points to the side of the edge line where the platform centre lies.
/// u: cable direction (platform -> frame), m: edge in the world, toCentre: centre - B.
inline double cableAngle(double ux, double uy, double mx, double my, double cx, double cy,
                         bool signedAngle) noexcept {
  const double len = std::sqrt(mx * mx + my * my);
  const double a = std::acos(std::clamp((ux * mx + uy * my) / len, -1.0, 1.0));  // (9)
  if (!signedAngle) return a;
  const double su = mx * uy - my * ux, sc = mx * cy - my * cx;
  return su * sc > 0 ? -a : a;
}

/// Monotone key of the signed angle of (9) without acos: s (1 - cos alpha), s = -1 inside;
/// m is a unit vector.
inline double cableAngleKey(double ux, double uy, double mx, double my, double cx, double cy,
                            bool signedAngle) noexcept {
  const double c = std::clamp(ux * mx + uy * my, -1.0, 1.0);  // m of unit length
  const double su = mx * uy - my * ux, sc = mx * cy - my * cx;
  return signedAngle && su * sc > 0 ? c - 1.0 : 1.0 - c;
}
/// The signed angle of a key of cableAngleKey.
inline double angleOfKey(double k) noexcept {
  return k >= 0 ? std::acos(1.0 - k) : -std::acos(1.0 + k);
}

/// Accumulates the per-point values into an evaluation.
struct Accumulator {
  CableVector sum, peak, fmax, invFmax;
  double sumK = 0, sumJ = 0, minK = kInf, minJ = kInf;
  double tmin = kInf, tmax = -kInf, ratio = 0, margin = kInf;
  double amin = kInf;
  int aminCable = -1, aminPoint = -1;
  int tensionBad = 0, angleBad = 0, ikBad = 0, good = 0;

  explicit Accumulator(const RobotModel& m) {
    const int n = m.numCables();
    sum.setZero(n), peak.setZero(n), fmax.resize(n), invFmax.resize(n);
    for (int i = 0; i < n; ++i) fmax[i] = m.cable(i).f_max, invFmax[i] = 1.0 / fmax[i];
  }
  template <class Tensions>
  void tensions(const Tensions& f, bool feasible, double width) {
    for (Eigen::Index i = 0; i < f.size(); ++i) {
      // C1 sees the tensions within [0, T_max]: where (8) fails the distribution is not
      // physical, the penalty (15) accounts for it, and C1 stays in [0, 1].
      const double fc = std::clamp(f[i], 0.0, fmax[i]);
      sum[i] += fc;
      peak[i] = std::max(peak[i], fc);
      tmin = std::min(tmin, f[i]);
      tmax = std::max(tmax, f[i]);
      ratio = std::max(ratio, f[i] * invFmax[i]);
    }
    margin = std::min(margin, width);
    if (!feasible) ++tensionBad;
  }
  /// The totals over n points into e; min_angle is the smallest angle (rad) or NaN.
  void store(int n, double min_angle, TaskEvaluation& e) const {
    e.points = n;
    e.kinematics_failures = ikBad;
    e.tension_violations = tensionBad;
    e.angle_violations = angleBad;
    e.min_angle = min_angle;
    e.min_angle_cable = aminCable, e.min_angle_point = aminPoint;
    const double g = std::max(good, 1);
    e.mean_tension = sum / g;
    e.peak_tension = peak;
    e.min_tension = tmin, e.max_tension = tmax;
    e.max_tension_ratio = ratio;
    e.min_tension_margin = margin;
    e.mean_dexterity = sumJ / g, e.mean_stiffness_ratio = sumK / g;
    e.min_dexterity = minJ, e.min_stiffness_ratio = minK;
  }
};

/// Eigenvalue ratio of a symmetric matrix of any size up to 6.
inline double eigenRatio(const DofMatrix& S) noexcept {
  Eigen::SelfAdjointEigenSolver<DofMatrix> es(S, Eigen::EigenvaluesOnly);
  const auto& ev = es.eigenvalues();
  return ev[ev.size() - 1] > 0 ? std::max(ev[0], 0.0) / ev[ev.size() - 1] : 0.0;
}

}  // namespace

std::string TaskOptions::validate() const {
  if (!(alpha_lim >= 0 && alpha_lim < 1.6)) return "alpha_lim must be in [0, pi/2) rad";
  double s = 0;
  for (double b : weights) {
    if (!(b >= 0 && b <= 1)) return "every weight beta must be in [0, 1]";
    s += b;
  }
  if (std::abs(s - 1.0) > 1e-9) return fmt::format("the weights must sum to 1 (20), got {}", s);
  if (!(penalty > 0) || !std::isfinite(penalty)) return "penalty psi must be positive";
  if (!std::isfinite(characteristic_length)) return "characteristic_length must be finite";
  if (external.size() > 0 && !external.allFinite()) return "external wrench must be finite";
  return {};
}

TaskSamples taskSamples(const Trajectory& t) {
  if (t.empty()) throw Error("task: the trajectory is empty");
  TaskSamples s;
  s.motion = t.motion();
  const int n = t.size();
  s.poses.reserve(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const Pose x = t.poses().col(j);
    const Pose xd = t.velocities().col(j), xdd = t.accelerations().col(j);
    Twist xi, a;
    if (twistFromPoseRate(s.motion, x, xd, xi) != DynamicsStatus::Ok ||
        twistRateFromPoseAcceleration(s.motion, x, xd, xdd, a) != DynamicsStatus::Ok)
      throw Error(fmt::format("task: cannot form the twist at knot {} (t = {} s)", j,
                              t.times()[static_cast<size_t>(j)]));
    s.poses.push_back(x);
    s.twists.push_back(xi);
    s.twist_rates.push_back(a);
    s.times.push_back(t.times()[static_cast<size_t>(j)]);
    const double th = s.motion == MotionPattern::PlanarRigid ? x[2] : 0.0;
    s.cos_theta.push_back(std::cos(th));
    s.sin_theta.push_back(std::sin(th));
  }
  return s;
}

double platformRadius(const RobotModel& model) noexcept {
  double r = 0;
  for (const Cable& c : model.cables()) r = std::max(r, c.attachment.point.norm());
  return r;
}

TaskEvaluator::TaskEvaluator(DesignFamily family, TaskSamples samples, TaskOptions options)
    : family_(std::move(family)), samples_(std::move(samples)), options_(std::move(options)) {
  if (const std::string v = options_.validate(); !v.empty()) throw Error("task options: " + v);
  if (samples_.size() == 0) throw Error("task: no trajectory samples");
  if (samples_.motion != family_.base.motion)
    throw Error(fmt::format("task: the trajectory is {} but family '{}' is {}",
                            shortName(samples_.motion), family_.name,
                            shortName(family_.base.motion)));
  const int d = cablekit::dof(samples_.motion);
  if (options_.external.size() == 0) options_.external = Wrench::Zero(d);
  if (options_.external.size() != d)
    throw Error(fmt::format("task: external wrench has {} values, expected {}",
                            options_.external.size(), d));
  if (options_.conditions.empty()) return;
  const RobotModel mid = family_.model(0.5 * (family_.lowerBounds() + family_.upperBounds()));
  for (size_t k = 0; k < options_.conditions.size(); ++k) {
    const TaskCondition& c = options_.conditions[k];
    std::string v = c.validate(samples_.motion);
    if (v.empty() && c.domain == TaskCondition::Domain::Region) v = c.region.validate(mid);
    if (!v.empty())
      throw Error(fmt::format("task condition {} '{}': {}", k + 1, c.text(samples_.motion), v));
  }
}

bool TaskEvaluator::fastPathApplies(const RobotModel& m) {
  if (m.motion() != MotionPattern::PlanarRigid || m.numCables() != 4 || m.numBlocks() != 0)
    return false;
  for (const Cable& c : m.cables()) {
    if (c.attachment.type != Attachment::Type::Point) return false;
    if (c.exit.block >= 0) return false;
    if (c.exit.type != FrameExit::Type::Eyelet && c.exit.type != FrameExit::Type::Pulley)
      return false;
  }
  return true;
}

TaskEvaluation TaskEvaluator::evaluate(const Eigen::VectorXd& p) const {
  return evaluate(family_.model(p));
}

TaskEvaluation TaskEvaluator::evaluate(const RobotModel& m) const {
  return fastPathApplies(m) && options_.stiffness != StiffnessWeights::Model ? evaluateFast(m)
                                                                             : evaluateGeneral(m);
}

// The planar fast path: 1R2T, 4 cables from fixed eyelets or pulleys to platform points. The same
// equations as the general path written for fixed sizes: Ennaiem (2)-(4) tangents, (5) with the
// planar mass matrix, (7) with the signed-minor null vector, (10)-(13) with closed-form 3x3
// eigenvalues. Tested against evaluateGeneral (tests/test_design_task.cpp).
TaskEvaluation TaskEvaluator::evaluateFast(const RobotModel& model) const {
  using Mat34 = Eigen::Matrix<double, 3, 4>;
  using Vec4 = Eigen::Vector4d;
  TaskEvaluation e;
  Accumulator acc(model);
  double P[4][2], b[4][2], rad[4], sig[4], fmin[4], fmax[4], mEdge[4][2];
  bool check[4];
  const UnitVectors edges = family_.collisionEdges(model.spec());
  for (int i = 0; i < 4; ++i) {
    const Cable& c = model.cable(i);
    P[i][0] = c.exit.point.x(), P[i][1] = c.exit.point.y();
    b[i][0] = c.attachment.point.x(), b[i][1] = c.attachment.point.y();
    rad[i] = c.exit.type == FrameExit::Type::Pulley ? c.exit.radius : 0.0;
    sig[i] = c.exit.axis.z() > 0 ? 1.0 : -1.0;  // counter-clockwise travel about +z: turn by +theta
    fmin[i] = c.f_min, fmax[i] = c.f_max;
    check[i] = edges.col(i).squaredNorm() > 0;
    const double inv = check[i] ? 1.0 / edges.col(i).norm() : 0.0;  // |R m| = |m|
    mEdge[i][0] = edges(0, i) * inv, mEdge[i][1] = edges(1, i) * inv;
  }
  const double L =
      options_.characteristic_length > 0 ? options_.characteristic_length : platformRadius(model);
  const double invL = 1.0 / L;
  const Platform& pl = model.platform();
  const double mass = pl.mass, izz = pl.inertia(2, 2);
  const Vec3 g = model.effectiveGravity();
  const Vec3 com = pl.com;
  const Wrench& wext = options_.external;
  const bool dyn = options_.dynamics;
  const bool centre = options_.tensions == TensionChoice::Centre;
  const double keyLim = 1.0 - std::cos(options_.alpha_lim);
  // The eigenvalue ratios of (12)-(13) are taken in batches by a vectorised closed form.
  detail::Sym3Batch dexBatch, stiffBatch;
  double dexRatio[detail::Sym3Batch::kCapacity], stiffRatio[detail::Sym3Batch::kCapacity];
  int queued = 0;
  const bool freeLength = options_.stiffness == StiffnessWeights::FreeLength;
  auto flush = [&] {
    detail::eigenRatios3(dexBatch, queued, dexRatio);
    if (freeLength) detail::eigenRatios3(stiffBatch, queued, stiffRatio);
    for (int k = 0; k < queued; ++k) {
      const double dex = std::sqrt(dexRatio[k]);
      const double stiff = freeLength ? stiffRatio[k] : dexRatio[k];  // Uniform: K = Ab Ab^T
      acc.sumJ += dex, acc.sumK += stiff;
      acc.minJ = std::min(acc.minJ, dex), acc.minK = std::min(acc.minK, stiff);
    }
    queued = 0;
  };
  const int n = samples_.size();
  for (int j = 0; j < n; ++j) {
    const Pose& x = samples_.poses[static_cast<size_t>(j)];
    const double cth = samples_.cos_theta[static_cast<size_t>(j)],
                 sth = samples_.sin_theta[static_cast<size_t>(j)];
    Mat34 A;
    Vec4 len;
    bool ok = true;
    double worstAngle = kInf;
    int worstCable = -1;
    for (int i = 0; i < 4; ++i) {
      const double rx = cth * b[i][0] - sth * b[i][1], ry = sth * b[i][0] + cth * b[i][1];
      const double dx = P[i][0] - x[0] - rx, dy = P[i][1] - x[1] - ry;
      const double D2 = dx * dx + dy * dy;
      const double l2 = D2 - rad[i] * rad[i];
      if (!(l2 > 1e-18)) {
        ok = false;
        break;
      }
      const double l = std::sqrt(l2);
      // Ennaiem (2)-(4): n_i = Rot(sigma theta_i) d_i / D_i, sin theta = R_p / D, cos = L / D.
      const double s = sig[i] * rad[i], invD2 = 1.0 / D2;
      const double ux = (l * dx - s * dy) * invD2, uy = (s * dx + l * dy) * invD2;
      A(0, i) = ux, A(1, i) = uy, A(2, i) = rx * uy - ry * ux;  // (6)
      len[i] = l;
      if (check[i]) {
        const double mx = cth * mEdge[i][0] - sth * mEdge[i][1],
                     my = sth * mEdge[i][0] + cth * mEdge[i][1];
        const double a = cableAngleKey(ux, uy, mx, my, -rx, -ry, options_.signed_angle);
        if (a < worstAngle) worstAngle = a, worstCable = i;
      }
    }
    if (!ok) {
      ++acc.ikBad, ++acc.tensionBad;
      continue;
    }
    ++acc.good;
    if (worstCable >= 0) {
      if (worstAngle < acc.amin)
        acc.amin = worstAngle, acc.aminCable = worstCable, acc.aminPoint = j;
      if (!(worstAngle > keyLim)) ++acc.angleBad;  // (9): alpha_i > alpha_lim
    }
    // Ennaiem (5): w = M a + c - f_g - F_ext, planar, centre of mass r = R com.
    Eigen::Vector3d w;
    {
      const double cx = cth * com.x() - sth * com.y(), cy = sth * com.x() + cth * com.y();
      double ax = 0, ay = 0, al = 0, om = 0;
      if (dyn) {
        const Twist& a = samples_.twist_rates[static_cast<size_t>(j)];
        ax = a[0], ay = a[1], al = a[2], om = samples_.twists[static_cast<size_t>(j)][2];
      }
      const double acx = ax - al * cy - om * om * cx, acy = ay + al * cx - om * om * cy;
      const double fx = mass * (acx - g.x()), fy = mass * (acy - g.y());
      w[0] = fx - wext[0];
      w[1] = fy - wext[1];
      w[2] = izz * al + (cx * fy - cy * fx) - wext[2];
    }
    // Ennaiem (7): T = A^+ w + lambda N, N the signed minors (A N = 0).
    // Signed minors from the 2x2 minors of the last two rows: det of columns i < j < k is
    // x_i m_jk - x_j m_ik + x_k m_ij with m_ij = y_i z_j - y_j z_i.
    const double m01 = A(1, 0) * A(2, 1) - A(1, 1) * A(2, 0),
                 m02 = A(1, 0) * A(2, 2) - A(1, 2) * A(2, 0);
    const double m03 = A(1, 0) * A(2, 3) - A(1, 3) * A(2, 0),
                 m12 = A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1);
    const double m13 = A(1, 1) * A(2, 3) - A(1, 3) * A(2, 1),
                 m23 = A(1, 2) * A(2, 3) - A(1, 3) * A(2, 2);
    Vec4 N;
    N[0] = A(0, 1) * m23 - A(0, 2) * m13 + A(0, 3) * m12;
    N[1] = -(A(0, 0) * m23 - A(0, 2) * m03 + A(0, 3) * m02);
    N[2] = A(0, 0) * m13 - A(0, 1) * m03 + A(0, 3) * m01;
    N[3] = -(A(0, 0) * m12 - A(0, 1) * m02 + A(0, 2) * m01);
    const double nn = N.norm();
    // A^+ w = A^T G^-1 w with G = A A^T; by Cauchy-Binet det G = |N|^2 (sum of squared minors).
    Eigen::Matrix3d G;
    G(0, 0) = A.row(0).squaredNorm(), G(1, 1) = A.row(1).squaredNorm(),
         G(2, 2) = A.row(2).squaredNorm();
    G(0, 1) = G(1, 0) = A.row(0).dot(A.row(1)), G(0, 2) = G(2, 0) = A.row(0).dot(A.row(2));
    G(1, 2) = G(2, 1) = A.row(1).dot(A.row(2));
    const double detG = nn * nn;
    const bool regular = nn > 0 && detG > 1e-14 * G.trace() * G.trace() * G.trace();
    if (regular) N *= (N.sum() < 0 ? -1.0 : 1.0) / nn;
    Eigen::Matrix3d adj;  // adjugate of the symmetric G
    adj(0, 0) = G(1, 1) * G(2, 2) - G(1, 2) * G(1, 2);
    adj(1, 1) = G(0, 0) * G(2, 2) - G(0, 2) * G(0, 2);
    adj(2, 2) = G(0, 0) * G(1, 1) - G(0, 1) * G(0, 1);
    adj(0, 1) = adj(1, 0) = G(0, 2) * G(1, 2) - G(0, 1) * G(2, 2);
    adj(0, 2) = adj(2, 0) = G(0, 1) * G(1, 2) - G(0, 2) * G(1, 1);
    adj(1, 2) = adj(2, 1) = G(0, 1) * G(0, 2) - G(0, 0) * G(1, 2);
    const Vec4 tp = regular ? Vec4(A.transpose() * (adj * w) * (1.0 / detG)) : Vec4::Zero();
    double lo = regular ? -kInf : kInf, hi = regular ? kInf : -kInf;
    for (int i = 0; i < 4; ++i) {  // (8)
      if (std::abs(N[i]) > 1e-12) {
        const double inv = 1.0 / N[i];
        const double a = (fmin[i] - tp[i]) * inv, bb = (fmax[i] - tp[i]) * inv;
        lo = std::max(lo, std::min(a, bb));
        hi = std::min(hi, std::max(a, bb));
      } else if (tp[i] < fmin[i] || tp[i] > fmax[i]) {
        lo = kInf, hi = -kInf;
      }
    }
    const bool feasible = lo <= hi;
    double lambda;
    if (!regular) {
      lambda = 0.0;
    } else if (!feasible) {
      lambda = std::isfinite(lo) && std::isfinite(hi) ? 0.5 * (lo + hi) : 0.0;
    } else if (!centre || !std::isfinite(lo) || !std::isfinite(hi)) {
      lambda = std::clamp(0.0, lo, hi);
    } else {
      lambda = 0.5 * (lo + hi);
    }
    const Vec4 T = tp + lambda * N;
    acc.tensions(T, feasible, feasible ? (hi - lo) * N.cwiseAbs().minCoeff() : 0.0);
    // (10)-(13): J_h = -A_bar^T with the rotational row of A divided by L, so A_bar A_bar^T is G
    // with its last row and column divided by L; K = A_bar diag(k) A_bar^T with k_i = 1 / l_i
    // scaled by l_1 l_2 l_3 l_4 (the ratio is scale-free; the products avoid four divisions).
    dexBatch.set(queued, G(0, 0), G(1, 1), G(2, 2) * invL * invL, G(0, 1), G(0, 2) * invL,
                 G(1, 2) * invL);
    if (freeLength) {
      const double k[4] = {len[1] * len[2] * len[3], len[0] * len[2] * len[3],
                           len[0] * len[1] * len[3], len[0] * len[1] * len[2]};
      double s00 = 0, s11 = 0, s22 = 0, s01 = 0, s02 = 0, s12 = 0;
      for (int i = 0; i < 4; ++i) {
        const double a0 = A(0, i), a1 = A(1, i), a2 = A(2, i) * invL;
        const double k0 = k[i] * a0, k1 = k[i] * a1, k2 = k[i] * a2;
        s00 += k0 * a0, s11 += k1 * a1, s22 += k2 * a2, s01 += k0 * a1, s02 += k0 * a2,
            s12 += k1 * a2;
      }
      stiffBatch.set(queued, s00, s11, s22, s01, s02, s12);
    }
    ++queued;
    if (queued == detail::Sym3Batch::kCapacity) flush();
  }
  flush();
  acc.store(n, acc.aminCable >= 0 ? angleOfKey(acc.amin) : kNaN, e);
  finish(model, e);
  return e;
}

TaskEvaluation TaskEvaluator::evaluateGeneral(const RobotModel& model, TaskProfile* prof) const {
  TaskEvaluation e;
  Accumulator acc(model);
  const int nc = model.numCables(), d = model.dof(), n = samples_.size();
  KinematicsData kin(model);
  const UnitVectors edges = family_.collisionEdges(model.spec());
  CableVector fmin(nc), fmax(nc);
  for (int i = 0; i < nc; ++i) fmin[i] = model.cable(i).f_min, fmax[i] = model.cable(i).f_max;
  const double L =
      options_.characteristic_length > 0 ? options_.characteristic_length : platformRadius(model);
  const Vec3 g = model.effectiveGravity();
  const Twist zero = Twist::Zero(d);
  if (prof) {
    prof->tensions.setZero(nc, n);
    prof->stiffness.assign(static_cast<size_t>(n), kNaN);
    prof->dexterity.assign(static_cast<size_t>(n), kNaN);
    prof->min_angle.assign(static_cast<size_t>(n), kNaN);
    prof->feasible.assign(static_cast<size_t>(n), 0);
  }
  NullSpaceResult ns;
  MinimumNormResult mn;
  for (int j = 0; j < n; ++j) {
    const Pose& x = samples_.poses[static_cast<size_t>(j)];
    if (inverseKinematics(model, x, kin, kStructure) != KinematicsStatus::Ok) {
      ++acc.ikBad, ++acc.tensionBad;
      continue;
    }
    ++acc.good;
    // (9) for the cables with an edge.
    double worst = kInf;
    int worstCable = -1;
    for (int i = 0; i < nc; ++i) {
      if (edges.col(i).squaredNorm() == 0) continue;
      const Vec3 m = kin.rotation * edges.col(i);
      const Vec3 toCentre = Vec3(x[0], x[1], 0.0) - kin.attach_point.col(i);
      const double a = cableAngle(kin.unit_vectors(0, i), kin.unit_vectors(1, i), m.x(), m.y(),
                                  toCentre.x(), toCentre.y(), options_.signed_angle);
      if (a < worst) worst = a, worstCable = i;
    }
    if (worstCable >= 0) {
      if (worst < acc.amin) acc.amin = worst, acc.aminCable = worstCable, acc.aminPoint = j;
      if (!(worst > options_.alpha_lim)) ++acc.angleBad;
      if (prof) prof->min_angle[static_cast<size_t>(j)] = worst;
    }
    // (5): the wrench the cables must exert.
    Wrench w;
    const Twist& xi = options_.dynamics ? samples_.twists[static_cast<size_t>(j)] : zero;
    const Twist& a = options_.dynamics ? samples_.twist_rates[static_cast<size_t>(j)] : zero;
    if (inverseDynamics(model, kin, xi, a, g, options_.external, w) != DynamicsStatus::Ok) {
      ++acc.tensionBad;
      continue;
    }
    // (7)-(8).
    const TensionResult* tr = nullptr;
    double width = 0;
    if (nc == d + 1) {
      nullSpaceTensions(kin.A, w, fmin, fmax,
                        options_.tensions == TensionChoice::Centre ? LambdaChoice::Centre
                                                                   : LambdaChoice::MinimumNorm,
                        ns);
      tr = &ns;
      if (ns.ok()) width = (ns.lambda_max - ns.lambda_min) * ns.null_vector.cwiseAbs().minCoeff();
    } else if (options_.tensions == TensionChoice::Centre) {
      nearestTensions(kin.A, w, fmin, fmax, 0.5 * (fmin + fmax), {}, mn);
      tr = &mn;
    } else {
      minimumNormTensions(kin.A, w, fmin, fmax, {}, mn);
      tr = &mn;
    }
    acc.tensions(tr->f, tr->ok(), width);
    // (10)-(13).
    double dex = 0;
    dexterity(model, kin, {L}, dex);
    StructureMatrix Ab;
    normalizedStructureMatrix(model, kin, L, Ab);
    CableVector k(nc);
    if (options_.stiffness == StiffnessWeights::Model) {
      cableStiffnesses(model, kin, {}, k);
    } else {
      for (int i = 0; i < nc; ++i)
        k[i] = options_.stiffness == StiffnessWeights::FreeLength ? 1.0 / kin.free_length[i] : 1.0;
    }
    const DofMatrix K = Ab * k.asDiagonal() * Ab.transpose();
    const double stiff = eigenRatio(K);
    acc.sumJ += dex, acc.sumK += stiff;
    acc.minJ = std::min(acc.minJ, dex), acc.minK = std::min(acc.minK, stiff);
    if (prof) {
      prof->tensions.col(j) = tr->f;
      prof->stiffness[static_cast<size_t>(j)] = stiff;
      prof->dexterity[static_cast<size_t>(j)] = dex;
      prof->feasible[static_cast<size_t>(j)] = tr->ok() ? 1 : 0;
    }
  }
  acc.store(n, acc.aminCable >= 0 ? acc.amin : kNaN, e);
  finish(model, e);
  return e;
}

void TaskEvaluator::finish(const RobotModel& model, TaskEvaluation& e) const {
  const int nc = model.numCables();
  // (11) both readings; (12), (13) from the means.
  double cb = 0, cp = 0;
  for (int i = 0; i < nc; ++i) {
    cb += e.mean_tension[i] / model.cable(i).f_max;
    cp += e.peak_tension[i] > 0 ? e.mean_tension[i] / e.peak_tension[i] : 1.0;
  }
  e.c1_bound = cb / nc, e.c1_per_cable_max = cp / nc;
  e.c1 =
      options_.c1_form == TensionCriterionForm::BoundNormalised ? e.c1_bound : e.c1_per_cable_max;
  e.c2 = 1.0 - e.mean_stiffness_ratio;
  e.c3 = 1.0 - e.mean_dexterity;
  if (e.kinematics_failures == e.points) e.c1 = e.c2 = e.c3 = 1.0;  // nothing evaluated
  // (17): exits on the frame boundary.
  e.frame_violations = 0;
  e.max_frame_distance = 0;
  if (family_.frame.mode != FrameConstraint::Mode::None)
    for (const Cable& c : model.cables()) {
      const double dist = family_.frame.distance(c.exit.point);
      e.max_frame_distance = std::max(e.max_frame_distance, dist);
      if (dist > family_.frame.tolerance) ++e.frame_violations;
    }
  // (15)-(17): psi when violated, graded by the violating fraction.
  const double psi = options_.penalty;
  auto pen = [&](int bad, int of) {
    if (bad == 0) return 0.0;
    return options_.graded_penalty ? psi * (1.0 + static_cast<double>(bad) / of) : psi;
  };
  e.penalty_tension = pen(e.tension_violations, e.points);
  e.penalty_angle = pen(e.angle_violations, e.points);
  e.penalty_frame = pen(e.frame_violations, nc);
  // Task conditions, through the general kinematics on both paths.
  e.conditions.clear();
  e.penalty_conditions = e.condition_terms = 0;
  e.condition_violations = 0;
  for (const TaskCondition& c : options_.conditions) {
    const ConditionResult r =
        conditionResult(c, conditionValue(model, c, samples_.poses), psi, options_.graded_penalty);
    e.penalty_conditions += r.penalty;
    e.condition_terms += r.term;
    if (!r.satisfied) ++e.condition_violations;
    e.conditions.push_back(r);
  }
  const auto& b = options_.weights;
  e.weighted = b[0] * e.c1 + b[1] * e.c2 + b[2] * e.c3;  // (19)
  e.objective = e.weighted + e.penalty_tension + e.penalty_angle + e.penalty_frame +
                e.penalty_conditions + e.condition_terms;
}

}  // namespace cablekit
