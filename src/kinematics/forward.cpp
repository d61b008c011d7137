#include "cablekit/kinematics/forward.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace cablekit {

const char* toString(ForwardStatus s) {
  switch (s) {
    case ForwardStatus::Converged:
      return "converged";
    case ForwardStatus::Singular:
      return "singular";
    case ForwardStatus::MaxIterations:
      return "max-iterations";
    case ForwardStatus::Failed:
      return "failed";
    case ForwardStatus::InvalidInput:
      return "invalid-input";
  }
  return "?";
}

std::string ForwardOptions::validate() const {
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(residual_tolerance >= 0)) return "residual_tolerance must be >= 0";
  if (!(step_tolerance >= 0)) return "step_tolerance must be >= 0";
  if (!(prior_weight >= 0 && std::isfinite(prior_weight))) return "prior_weight must be >= 0";
  if (!(initial_damping > 0)) return "initial_damping must be > 0";
  if (!(singular_ratio >= 0 && singular_ratio < 1)) return "singular_ratio must be in [0, 1)";
  if (!(accept_residual > 0)) return "accept_residual must be > 0";
  return {};
}

ForwardWorkspace::ForwardWorkspace(const RobotModel& model) : kin(model), trial(model) {}

namespace {

struct Attempt {
  Pose x;
  double cost = 0;     // the objective: squared length residual plus the prior's term
  double lengths = 0;  // squared length residual
  int iterations = 0;
  bool ok = false;  // reached a point where IK is valid
  bool stationary = false;
};

/// One Levenberg-Marquardt run from x0 on |l(x) - target|^2 + w^2 |x - x0|^2 (w: the prior's
/// weight, 0: none). `cur` ends holding the kinematics of the final pose.
void levenbergMarquardt(const RobotModel& model, const CableVector& target,
                        const BlockVector& blocks, const Pose& x0, double w,
                        const ForwardOptions& o, KinematicsData*& cur, KinematicsData*& trial,
                        Attempt& a) noexcept {
  const int n = model.numCables(), m = model.dof();
  a.x = x0;
  a.iterations = 0;
  a.ok = false;
  a.stationary = false;
  if (inverseKinematics(model, a.x, blocks, *cur, kAll) != KinematicsStatus::Ok) return;
  a.ok = true;
  CableVector r = cur->length - target;
  a.lengths = a.cost = r.squaredNorm();
  const double tol2 = o.residual_tolerance * o.residual_tolerance * n;
  const double w2 = w * w;
  double lambda = o.initial_damping;
  DofMatrix JtJ(m, m), H(m, m);
  Pose g(m), delta(m), xt(m);
  for (; a.iterations < o.max_iterations; ++a.iterations) {
    if (a.lengths <= tol2) {
      a.stationary = true;
      return;
    }
    JtJ.noalias() = cur->J.transpose() * cur->J;
    g.noalias() = cur->J.transpose() * r;
    if (w2 > 0) {
      JtJ.diagonal().array() += w2;
      g += w2 * (a.x - x0);
    }
    const double scale = JtJ.diagonal().maxCoeff();
    bool accepted = false;
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      H = JtJ;
      for (int k = 0; k < m; ++k) H(k, k) += lambda * (JtJ(k, k) + 1e-9 * scale) + 1e-300;
      Eigen::LDLT<DofMatrix> ldlt(H);
      delta = -ldlt.solve(g);
      if (!delta.allFinite()) {
        lambda *= 10;
        continue;
      }
      if (delta.norm() <= o.step_tolerance * (1.0 + a.x.norm())) {  // no step left to try
        a.stationary = true;
        ++a.iterations;
        return;
      }
      xt = a.x + delta;
      if (inverseKinematics(model, xt, blocks, *trial, kAll) == KinematicsStatus::Ok) {
        const double lt = (trial->length - target).squaredNorm();
        const double ct = lt + (w2 > 0 ? w2 * (xt - x0).squaredNorm() : 0.0);
        if (ct < a.cost) {
          std::swap(cur, trial);
          a.x = xt;
          r = cur->length - target;
          a.cost = ct;
          a.lengths = lt;
          lambda = std::max(lambda * 0.2, 1e-12);
          accepted = true;
          break;
        }
      }
      lambda *= 10;
    }
    if (!accepted || delta.norm() <= o.step_tolerance * (1.0 + a.x.norm())) {
      a.stationary = true;
      ++a.iterations;
      return;
    }
  }
}

double conditionOf(const KinematicsData& k) noexcept {
  const DofMatrix JtJ = k.J.transpose() * k.J;
  Eigen::LLT<DofMatrix> llt(JtJ);
  if (llt.info() != Eigen::Success) return 0.0;
  return std::sqrt(std::max(0.0, llt.rcond()));
}

}  // namespace

void forwardKinematics(const RobotModel& model, const CableVector& lengths, const Pose& start,
                       const ForwardOptions& options, ForwardWorkspace& ws,
                       ForwardResult& result) noexcept {
  forwardKinematics(model, lengths, model.homeBlocks(), start, options, ws, result);
}

void forwardKinematics(const RobotModel& model, const CableVector& lengths,
                       const BlockVector& blocks, const Pose& start, const ForwardOptions& o,
                       ForwardWorkspace& ws, ForwardResult& res) noexcept {
  const int n = model.numCables(), m = model.dof();
  res.iterations = 0;
  res.starts = 0;
  res.residual = 0;
  res.condition = 0;
  const bool startOk = start.size() == m && start.allFinite();
  res.pose = startOk ? start : model.home();
  if (lengths.size() != n || !lengths.allFinite() || blocks.size() != model.numBlocks() ||
      !blocks.allFinite()) {
    res.status = ForwardStatus::InvalidInput;
    return;
  }
  KinematicsData* cur = &ws.kin;
  KinematicsData* trial = &ws.trial;
  const double accept2 = o.accept_residual * o.accept_residual * n;

  Attempt best, a;
  best.ok = false;
  bool haveBest = false;
  bool curIsBest = false;  // *cur holds the kinematics at best.x (the last attempt was the best)
  auto consider = [&](const Pose& seed, double w) {
    levenbergMarquardt(model, lengths, blocks, seed, w, o, cur, trial, a);
    ++res.starts;
    res.iterations += a.iterations;
    curIsBest = false;
    if (a.ok && (!haveBest || a.lengths < best.lengths)) {
      best = a;
      haveBest = true;
      curIsBest = true;
    }
    return haveBest && best.lengths <= accept2 && best.stationary;
  };

  // The prior holds only the warm start's directions; the other seeds search without it.
  bool done = false;
  if (!o.cold_start && startOk) done = consider(start, o.prior_weight);
  if (!done) done = consider(model.home(), 0.0);
  if (!done) {
    const Pose lo = model.workspaceMin(), hi = model.workspaceMax();
    done = consider(Pose(0.5 * (lo + hi)), 0.0);
    // Corners of the box at its quarter points, then the centre of each face.
    const int corners = 1 << m;
    Pose seed(m);
    for (int c = 0; c < corners && !done; ++c) {
      for (int k = 0; k < m; ++k) seed[k] = lo[k] + ((c >> k) & 1 ? 0.75 : 0.25) * (hi[k] - lo[k]);
      done = consider(seed, 0.0);
    }
  }
  if (!haveBest) {
    res.status = ForwardStatus::Failed;
    return;
  }
  res.pose = canonicalPose(model.motion(), best.x);
  res.residual = std::sqrt(best.lengths / n);
  // Recompute the kinematics at the chosen pose where the scratch holds a later attempt (or the
  // canonical form moved an angle).
  if ((!curIsBest || res.pose != best.x) &&
      inverseKinematics(model, res.pose, blocks, *cur, kAll) != KinematicsStatus::Ok) {
    res.status = ForwardStatus::Failed;
    return;
  }
  res.condition =
      o.estimate_condition ? conditionOf(*cur) : std::numeric_limits<double>::quiet_NaN();
  if (best.lengths > accept2 && !best.stationary) {
    res.status = ForwardStatus::MaxIterations;
  } else if (o.estimate_condition && res.condition < o.singular_ratio) {
    res.status = ForwardStatus::Singular;
  } else if (best.lengths > accept2) {
    res.status = ForwardStatus::Failed;  // stationary but the lengths are not reproduced
  } else {
    res.status = ForwardStatus::Converged;
  }
}

// ---------------------------------------------------------------------------------------------
// Involute method (thesis 5.6.1). For a cable reeled on a pulley of radius r with unreeling sense
// s (+1 counter-clockwise about +z), reference angle phi_ref and measured length l (= r alpha,
// alpha being the thesis' encoder angle), the free span is r theta and the tangent point sits at
// phi = phi_ref + s (alpha - theta). The cable tip lies on the involute
//   P(theta) = c + r chat(phi) + k r theta s perp(chat(phi)),   k = exp(f / EA)      (5.6), (5.22)
// and dP/dtheta = r s (k - 1) perp(chat) + k r theta chat.
namespace {

struct InvoluteCable {
  Eigen::Vector2d c;
  double r, s, phiRef, alpha, k;
  Eigen::Vector2d pos(double th) const {
    const double phi = phiRef + s * (alpha - th);
    const Eigen::Vector2d ch(std::cos(phi), std::sin(phi)), pe(-ch.y(), ch.x());
    return c + r * ch + k * r * th * s * pe;
  }
  Eigen::Vector2d d1(double th) const {
    const double phi = phiRef + s * (alpha - th);
    const Eigen::Vector2d ch(std::cos(phi), std::sin(phi)), pe(-ch.y(), ch.x());
    return r * s * (k - 1) * pe + k * r * th * ch;
  }
  Eigen::Vector2d d2(double th) const {
    // d/dtheta of d1, with d chat/dtheta = -s perp, d perp/dtheta = s chat.
    const double phi = phiRef + s * (alpha - th);
    const Eigen::Vector2d ch(std::cos(phi), std::sin(phi)), pe(-ch.y(), ch.x());
    return r * s * (k - 1) * s * ch + k * r * ch + k * r * th * (-s) * pe;
  }
};

}  // namespace

namespace {

bool involuteUsable(const RobotModel& model, int i) noexcept {
  if (i < 0 || i >= model.numCables()) return false;
  const Cable& c = model.cable(i);
  return c.exit.type == FrameExit::Type::Pulley && c.exit.block < 0 &&
         c.attachment.type == Attachment::Type::Point && c.attachment.point.norm() == 0.0;
}

}  // namespace

std::pair<int, int> involuteCablePair(const RobotModel& model) noexcept {
  if (model.motion() != MotionPattern::PlanarPoint) return {-1, -1};
  int a = -1;
  for (int i = 0; i < model.numCables(); ++i) {
    if (!involuteUsable(model, i)) continue;
    if (a < 0) {
      a = i;
    } else {
      return {a, i};
    }
  }
  return {-1, -1};
}

void involuteForwardKinematics(const RobotModel& model, const CableVector& lengths, int ia, int ib,
                               const InvoluteOptions& o, ForwardResult& res) noexcept {
  res.iterations = 0;
  res.starts = 1;
  res.residual = 0;
  res.condition = 0;
  res.pose = model.home();
  const int n = model.numCables();
  if (model.motion() != MotionPattern::PlanarPoint || ia == ib || !involuteUsable(model, ia) ||
      !involuteUsable(model, ib) || lengths.size() != n || !lengths.allFinite() ||
      !std::isfinite(o.tension_a) || !std::isfinite(o.tension_b)) {
    res.status = ForwardStatus::InvalidInput;
    return;
  }
  auto make = [&](int i, double f) {
    const Cable& c = model.cable(i);
    InvoluteCable ic;
    ic.c = c.exit.point.head<2>();
    ic.r = c.exit.radius;
    ic.s = c.exit.axis.z() > 0 ? 1.0 : -1.0;
    ic.phiRef = std::atan2(c.exit.reference.y(), c.exit.reference.x());
    ic.alpha = lengths[i] / ic.r;
    ic.k = c.ea > 0 ? std::exp(f / c.ea) : 1.0;  // (5.21)
    return ic;
  };
  const InvoluteCable A = make(ia, o.tension_a), B = make(ib, o.tension_b);

  // Feasible range and initial guess (5.16)-(5.18), generalised: the wrap angle alpha - theta of
  // each cable stays within the range it spans over the workspace box; start at its centre.
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  {
    KinematicsData kd(model);
    const Pose wl = model.workspaceMin(), wh = model.workspaceMax();
    for (int cx = 0; cx <= 2; ++cx)
      for (int cy = 0; cy <= 2; ++cy) {
        Pose p(2);
        p << wl[0] + 0.5 * cx * (wh[0] - wl[0]), wl[1] + 0.5 * cy * (wh[1] - wl[1]);
        if (inverseKinematics(model, p, kd, kLengthsOnly) != KinematicsStatus::Ok) continue;
        const int idx[2] = {ia, ib};
        for (int j = 0; j < 2; ++j) {
          lo[j] = std::min(lo[j], kd.exit_wrap[idx[j]]);
          hi[j] = std::max(hi[j], kd.exit_wrap[idx[j]]);
        }
      }
  }
  if (!(lo[0] <= hi[0] && lo[1] <= hi[1])) {
    res.status = ForwardStatus::Failed;
    return;
  }
  // Pad the range by a quarter of a turn on each side, as (5.16) allows a quarter turn in all.
  const double pad = std::numbers::pi / 4;
  double thLo[2], thHi[2];
  const InvoluteCable* cs[2] = {&A, &B};
  for (int j = 0; j < 2; ++j) {
    thLo[j] = cs[j]->alpha - (hi[j] + pad);
    thHi[j] = cs[j]->alpha - std::max(0.0, lo[j] - pad);
    thLo[j] = std::max(thLo[j], 0.0);  // the free span cannot be negative
  }
  Eigen::Vector2d th(0.5 * (thLo[0] + thHi[0]), 0.5 * (thLo[1] + thHi[1]));
  if (!(thLo[0] < thHi[0] && thLo[1] < thHi[1])) {
    res.status = ForwardStatus::Failed;
    return;
  }
  auto f = [&](const Eigen::Vector2d& t) { return (A.pos(t[0]) - B.pos(t[1])).squaredNorm(); };
  auto clampStep = [&](const Eigen::Vector2d& t, const Eigen::Vector2d& d) {
    // Largest step fraction (<= 1) keeping t + a d inside the feasible box.
    double amax = 1.0;
    for (int j = 0; j < 2; ++j) {
      if (d[j] > 0) amax = std::min(amax, 0.999 * (thHi[j] - t[j]) / d[j]);
      if (d[j] < 0) amax = std::min(amax, 0.999 * (thLo[j] - t[j]) / d[j]);
    }
    return std::max(amax, 0.0);
  };
  const double rr = 0.5 * (A.r + B.r);
  double fx = f(th);
  for (int it = 0; it < o.max_iterations; ++it) {
    res.iterations = it + 1;
    if (std::sqrt(fx) / rr < o.tolerance) break;
    const Eigen::Vector2d F = A.pos(th[0]) - B.pos(th[1]);
    Eigen::Matrix2d J;
    J.col(0) = A.d1(th[0]);
    J.col(1) = -B.d1(th[1]);
    const Eigen::Vector2d g = 2.0 * J.transpose() * F;
    Eigen::Matrix2d H = 2.0 * J.transpose() * J;  // (5.11)-(5.13): Newton step on f = |F|^2
    H(0, 0) += 2.0 * F.dot(A.d2(th[0]));
    H(1, 1) -= 2.0 * F.dot(B.d2(th[1]));
    Eigen::Vector2d d;
    const bool newton = it >= o.steepest_descent_steps && H.determinant() > 0 && H.trace() > 0;
    d = newton ? Eigen::Vector2d(-H.ldlt().solve(g))
               : Eigen::Vector2d(-0.5 * g / std::max(g.norm(), 1e-300));
    if (!newton && it >= o.steepest_descent_steps) {
      // Indefinite Hessian: Gauss-Newton direction, which is always a descent direction.
      d = -(J.transpose() * J + 1e-12 * Eigen::Matrix2d::Identity())
               .ldlt()
               .solve(J.transpose() * F);
    }
    // Step length by backtracking, constrained to the feasible range (thesis step 3).
    double step = clampStep(th, d);
    bool moved = false;
    for (int k = 0; k < 40 && step > 0; ++k, step *= 0.5) {
      const Eigen::Vector2d tn = th + step * d;
      const double fn = f(tn);
      if (fn < fx) {
        th = tn;
        fx = fn;
        moved = true;
        break;
      }
    }
    if (!moved) break;
  }
  const Eigen::Vector2d P = A.pos(th[0]);
  res.pose.resize(2);
  res.pose[0] = P.x();
  res.pose[1] = P.y();
  res.residual = std::sqrt(fx);
  Eigen::Matrix2d J;
  J.col(0) = A.d1(th[0]);
  J.col(1) = -B.d1(th[1]);
  Eigen::JacobiSVD<Eigen::Matrix2d> svd(J);
  const auto sv = svd.singularValues();
  res.condition = sv[0] > 0 ? sv[1] / sv[0] : 0.0;
  if (!res.pose.allFinite()) {
    res.pose = model.home();
    res.status = ForwardStatus::Failed;
  } else if (res.residual > 1e-9) {
    res.status =
        res.iterations >= o.max_iterations ? ForwardStatus::MaxIterations : ForwardStatus::Failed;
  } else if (res.condition < 1e-9) {
    res.status = ForwardStatus::Singular;
  } else {
    res.status = ForwardStatus::Converged;
  }
}

}  // namespace cablekit
