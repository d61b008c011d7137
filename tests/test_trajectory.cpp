// Trajectories, time laws, paths and resampling (docs/exercises.md): closed forms, finite
// differences, polynomial exactness and independent arclength sums.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "cablekit/error.hpp"
#include "cablekit/model/load.hpp"
#include "cablekit/statics/exercise_check.hpp"
#include "cablekit/trajectory/exercises.hpp"
#include "cablekit/trajectory/trajectory.hpp"
#include "support.hpp"

using namespace cablekit;

namespace {

constexpr double kPi = std::numbers::pi;

TimeLaw law(TimeLaw::Type t, double a = 0.25, double j = 0.25) {
  TimeLaw l;
  l.type = t;
  l.accel_fraction = a;
  l.jerk_fraction = j;
  return l;
}

std::vector<TimeLaw> allLaws() {
  return {law(TimeLaw::Type::MinimumJerk),      law(TimeLaw::Type::Trapezoidal, 0.3),
          law(TimeLaw::Type::Trapezoidal, 0.5), law(TimeLaw::Type::SCurve, 0.3, 0.25),
          law(TimeLaw::Type::SCurve, 0.5, 0.5), law(TimeLaw::Type::SCurve, 0.2, 0.1)};
}

/// Position of the platform origin (translation coordinates).
Eigen::VectorXd origin(const Trajectory& tr, const Pose& q) {
  return q.head(translationDof(tr.motion()));
}

/// Path length by a dense chord sum over `n` equal time steps (independent of the quadrature).
double chordLength(const Trajectory& tr, double t0, double t1, int n) {
  TrajectoryState a, b;
  tr.evaluate(t0, a);
  double L = 0;
  for (int k = 1; k <= n; ++k) {
    tr.evaluate(t0 + (t1 - t0) * k / n, b);
    L += (origin(tr, b.pose) - origin(tr, a.pose)).norm();
    a = b;
  }
  return L;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Time laws

TEST(TimeLaw, MinimumJerkClosedForms) {
  const TimeLaw mj;
  // Boundary conditions: s = 0, 1 and zero velocity and acceleration at both ends.
  for (double tau : {0.0, 1.0}) {
    const TimeLawValue v = evaluateTimeLaw(mj, tau);
    EXPECT_DOUBLE_EQ(v.s, tau);
    EXPECT_EQ(v.ds, 0.0);
    EXPECT_EQ(v.dds, 0.0);
  }
  EXPECT_NEAR(evaluateTimeLaw(mj, 0.5).s, 0.5, 1e-15);
  // Peaks by a dense search against the published closed forms 1.875 d/T and 5.7735 d/T^2.
  double vmax = 0, amax = 0, tauA = 0;
  for (int i = 0; i <= 200000; ++i) {
    const double tau = i / 200000.0;
    const TimeLawValue v = evaluateTimeLaw(mj, tau);
    vmax = std::max(vmax, v.ds);
    if (std::abs(v.dds) > amax) amax = std::abs(v.dds), tauA = tau;
  }
  EXPECT_NEAR(vmax, 1.875, 1e-9);
  EXPECT_NEAR(amax, 5.7735026919, 1e-7);
  EXPECT_NEAR(tauA, (3 - std::sqrt(3.0)) / 6, 1e-5);
  EXPECT_NEAR(peakVelocity(mj), 1.875, 1e-15);
  EXPECT_NEAR(peakAcceleration(mj), 5.7735026919, 1e-9);
}

TEST(TimeLaw, MinimumJerkMatchesFactoredDerivatives) {
  // The derivatives of 10 t^3 - 15 t^4 + 6 t^5 in factored form (Flash & Hogan 1985):
  // s' = 30 t^2 (1 - t)^2, s'' = 60 t (1 - t)(1 - 2 t), s(3) = 60 (1 - 6 t + 6 t^2); the jerk
  // against a central difference of s''.
  const TimeLaw mj;
  for (int i = 0; i <= 1000; ++i) {
    const double t = i / 1000.0;
    const TimeLawValue v = evaluateTimeLaw(mj, t);
    EXPECT_NEAR(v.s, t * t * t * (6 * t * t - 15 * t + 10), 4e-15);
    EXPECT_NEAR(v.ds, 30 * t * t * (1 - t) * (1 - t), 1e-14);
    EXPECT_NEAR(v.dds, 60 * t * (1 - t) * (1 - 2 * t), 1e-13);
    if (i > 0 && i < 1000) {
      const double h = 1e-5;
      const double jerk =
          (evaluateTimeLaw(mj, t + h).dds - evaluateTimeLaw(mj, t - h).dds) / (2 * h);
      EXPECT_NEAR(jerk, 60 * (1 - 6 * t + 6 * t * t), 1e-7) << t;
    }
  }
  // Clamped outside [0, 1]; NaN maps to the start.
  EXPECT_EQ(evaluateTimeLaw(mj, -0.5).s, 0.0);
  EXPECT_EQ(evaluateTimeLaw(mj, 1.5).s, 1.0);
  EXPECT_EQ(evaluateTimeLaw(mj, std::nan("")).s, 0.0);
}

TEST(TimeLaw, DerivativesMatchFiniteDifferences) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.001, 0.999);
  for (const TimeLaw& l : allLaws()) {
    const auto bps = timeLawBreakpoints(l);
    for (int i = 0; i < 500; ++i) {
      const double tau = u(rng), h = 1e-6;
      bool nearBreak = false;
      for (double b : bps) nearBreak |= std::abs(tau - b) < 1e-4;
      if (nearBreak) continue;
      const TimeLawValue v = evaluateTimeLaw(l, tau), p = evaluateTimeLaw(l, tau + h),
                         m = evaluateTimeLaw(l, tau - h);
      EXPECT_NEAR(v.ds, (p.s - m.s) / (2 * h), 1e-8) << toString(l.type) << " tau " << tau;
      EXPECT_NEAR(v.dds, (p.ds - m.ds) / (2 * h), 1e-6) << toString(l.type) << " tau " << tau;
    }
  }
}

TEST(TimeLaw, TrapezoidalAndSCurveClosedForms) {
  for (const TimeLaw& l : allLaws()) {
    if (l.type == TimeLaw::Type::MinimumJerk) continue;
    // Boundary values, and the velocity integrates to 1 (Simpson on 20000 panels).
    EXPECT_NEAR(evaluateTimeLaw(l, 0).s, 0, 1e-15);
    EXPECT_NEAR(evaluateTimeLaw(l, 1).s, 1, 1e-15);
    EXPECT_NEAR(evaluateTimeLaw(l, 0).ds, 0, 1e-15);
    EXPECT_NEAR(evaluateTimeLaw(l, 1).ds, 0, 1e-15);
    const int n = 20000;
    double integral = 0, vmax = 0, amax = 0;
    for (int i = 0; i <= n; ++i) {
      const TimeLawValue v = evaluateTimeLaw(l, static_cast<double>(i) / n);
      integral += (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) * v.ds;
      vmax = std::max(vmax, v.ds);
      amax = std::max(amax, std::abs(v.dds));
    }
    EXPECT_NEAR(integral / (3.0 * n), 1.0, 1e-7) << toString(l.type);
    // Cruise speed V = 1 / (1 - a): the area a V / 2 + (1 - 2a) V + a V / 2 = 1.
    EXPECT_NEAR(vmax, 1 / (1 - l.accel_fraction), 1e-12);
    EXPECT_NEAR(peakVelocity(l), vmax, 1e-12);
    EXPECT_NEAR(peakAcceleration(l), amax, 1e-9);
    // Midpoint symmetry: s(1/2) = 1/2.
    EXPECT_NEAR(evaluateTimeLaw(l, 0.5).s, 0.5, 1e-14);
  }
  // Trapezoidal: constant acceleration V/a during the first phase.
  const TimeLaw tz = law(TimeLaw::Type::Trapezoidal, 0.2);
  EXPECT_NEAR(evaluateTimeLaw(tz, 0.1).dds, 1.25 / 0.2, 1e-12);
  EXPECT_NEAR(evaluateTimeLaw(tz, 0.1).s, 0.5 * 6.25 * 0.01, 1e-14);
  // S-curve: the acceleration is continuous at every breakpoint (jerk-limited).
  const TimeLaw sc = law(TimeLaw::Type::SCurve, 0.3, 0.25);
  for (double b : timeLawBreakpoints(sc))
    EXPECT_NEAR(evaluateTimeLaw(sc, b - 1e-12).dds, evaluateTimeLaw(sc, b + 1e-12).dds, 1e-9);
  EXPECT_FALSE(law(TimeLaw::Type::SCurve, 0.6).validate().empty());
  EXPECT_FALSE(law(TimeLaw::Type::SCurve, 0.3, 0).validate().empty());
  EXPECT_TRUE(law(TimeLaw::Type::Trapezoidal, 0.5, 0).validate().empty());
  EXPECT_EQ(parseTimeLawType("s_curve"), TimeLaw::Type::SCurve);
  EXPECT_FALSE(parseTimeLawType("minjerk").has_value());
}

// ---------------------------------------------------------------------------------------------
// Trajectories from samples

TEST(Trajectory, SplineIsExactForCubics) {
  // A not-a-knot cubic spline reproduces any cubic: knot derivatives and values between knots.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.05, 0.4);
  std::vector<double> t = {0.0};
  for (int k = 0; k < 12; ++k) t.push_back(t.back() + u(rng));
  // Dynamic-size results (GCC 12 misreads fixed 2-vectors mixed with Pose as out of bounds).
  auto vec2 = [](double a, double b) {
    Eigen::VectorXd v(2);
    v << a, b;
    return v;
  };
  auto f = [&](double x) { return vec2(x * x * x - 2 * x * x + 0.5, -0.3 * x * x * x + x); };
  auto df = [&](double x) { return vec2(3 * x * x - 4 * x, -0.9 * x * x + 1); };
  auto ddf = [&](double x) { return vec2(6 * x - 4, -1.8 * x); };
  Eigen::MatrixXd q(2, static_cast<Eigen::Index>(t.size()));
  for (size_t k = 0; k < t.size(); ++k) q.col(static_cast<Eigen::Index>(k)) = f(t[k]);
  const Trajectory tr(MotionPattern::PlanarPoint, t, q);
  EXPECT_FALSE(tr.velocitiesGiven());
  for (size_t k = 0; k < t.size(); ++k) {
    EXPECT_LT((tr.velocities().col(static_cast<Eigen::Index>(k)) - df(t[k])).norm(), 1e-10);
    EXPECT_LT((tr.accelerations().col(static_cast<Eigen::Index>(k)) - ddf(t[k])).norm(), 1e-9);
  }
  TrajectoryState st;
  for (double x = t.front(); x <= t.back(); x += 0.0137) {
    ASSERT_EQ(tr.evaluate(x, st), TrajectoryStatus::Ok);
    EXPECT_LT((st.pose - f(x)).norm(), 1e-12);
    EXPECT_LT((st.velocity - df(x)).norm(), 1e-10);
    EXPECT_LT((st.acceleration - ddf(x)).norm(), 1e-9);
  }
}

TEST(Trajectory, CentralDifferencesAreExactForParabolas) {
  const std::vector<double> t = {0, 0.1, 0.35, 0.4, 0.8, 1.0};
  Eigen::MatrixXd q(2, 6);
  for (int k = 0; k < 6; ++k)
    q.col(k) << 3 * t[static_cast<size_t>(k)] * t[static_cast<size_t>(k)] - 1,
        2 * t[static_cast<size_t>(k)];
  const Trajectory tr(MotionPattern::PlanarPoint, t, q, {}, {},
                      DerivativeMethod::CentralDifference);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(tr.velocities()(0, k), 6 * t[static_cast<size_t>(k)], 1e-12);
    EXPECT_NEAR(tr.velocities()(1, k), 2, 1e-12);
    EXPECT_NEAR(tr.accelerations()(0, k), 6, 1e-10);
  }
}

TEST(Trajectory, EstimatedDerivativesConvergeToAnalytic) {
  // sin on a non-uniform grid: the spline's knot velocity error falls like h^3 or faster, the
  // acceleration error like h^2; central differences like h^2 and h^1 (ends one-sided).
  auto errors = [](int n, DerivativeMethod m) {
    std::vector<double> t;
    for (int k = 0; k < n; ++k) {
      const double x = static_cast<double>(k) / (n - 1);
      t.push_back(2 * kPi * (x + 0.1 * std::sin(2 * kPi * x) / (2 * kPi)));
    }
    Eigen::MatrixXd q(2, n);
    for (int k = 0; k < n; ++k)
      q.col(k) << std::sin(t[static_cast<size_t>(k)]), std::cos(t[static_cast<size_t>(k)]);
    const Trajectory tr(MotionPattern::PlanarPoint, t, q, {}, {}, m);
    double ev = 0, ea = 0, ep = 0;
    for (int k = 0; k < n; ++k) {
      const double x = t[static_cast<size_t>(k)];
      ev = std::max(ev, std::abs(tr.velocities()(0, k) - std::cos(x)));
      ea = std::max(ea, std::abs(tr.accelerations()(0, k) + std::sin(x)));
    }
    TrajectoryState st;
    for (double x = 0; x < 2 * kPi; x += 0.01) {
      tr.evaluate(x, st);
      ep = std::max(ep, std::abs(st.pose[0] - std::sin(x)));
    }
    return std::array<double, 3>{ev, ea, ep};
  };
  const auto s1 = errors(41, DerivativeMethod::Spline), s2 = errors(81, DerivativeMethod::Spline);
  EXPECT_GT(s1[0] / s2[0], 7.0);   // ~2^3
  EXPECT_GT(s1[1] / s2[1], 3.5);   // ~2^2
  EXPECT_GT(s1[2] / s2[2], 12.0);  // ~2^4
  EXPECT_LT(s2[0], 2e-4);
  EXPECT_LT(s2[2], 1e-5);
  const auto c1 = errors(41, DerivativeMethod::CentralDifference),
             c2 = errors(81, DerivativeMethod::CentralDifference);
  EXPECT_GT(c1[0] / c2[0], 3.5);
  EXPECT_GT(c1[1] / c2[1], 1.8);
  EXPECT_LT(c2[0], 1e-2);
}

TEST(Trajectory, HermitePiecesAreExactForQuintics) {
  // Given position, velocity and acceleration at two knots, a quintic is reproduced exactly.
  auto p = [](double x) {
    return 1 - 2 * x + 0.5 * x * x + 3 * std::pow(x, 3) - std::pow(x, 4) + 0.7 * std::pow(x, 5);
  };
  auto v = [](double x) { return -2 + x + 9 * x * x - 4 * std::pow(x, 3) + 3.5 * std::pow(x, 4); };
  auto a = [](double x) { return 1 + 18 * x - 12 * x * x + 14 * std::pow(x, 3); };
  const std::vector<double> t = {0.2, 1.3};
  Eigen::MatrixXd q(2, 2), qd(2, 2), qdd(2, 2);
  for (int k = 0; k < 2; ++k) {
    const double x = t[static_cast<size_t>(k)];
    q.col(k) << p(x), 0;
    qd.col(k) << v(x), 0;
    qdd.col(k) << a(x), 0;
  }
  const Trajectory tr(MotionPattern::PlanarPoint, t, q, qd, qdd);
  EXPECT_TRUE(tr.velocitiesGiven() && tr.accelerationsGiven());
  TrajectoryState st;
  for (double x = 0.2; x <= 1.3; x += 0.01) {
    tr.evaluate(x, st);
    EXPECT_NEAR(st.pose[0], p(x), 1e-12);
    EXPECT_NEAR(st.velocity[0], v(x), 1e-11);
    EXPECT_NEAR(st.acceleration[0], a(x), 1e-10);
  }
}

TEST(Trajectory, EvaluationOutsideAndHints) {
  const std::vector<double> t = {1, 2, 2.5, 4};
  Eigen::MatrixXd q(3, 4);
  q << 0, 1, 2, 3, 0, -1, 0, 1, 0, 0.1, 0.2, 0.1;
  const Trajectory tr(MotionPattern::PlanarRigid, t, q);
  TrajectoryState st;
  EXPECT_EQ(tr.evaluate(0.5, st), TrajectoryStatus::BeforeStart);
  EXPECT_EQ(st.pose, Pose(q.col(0)));
  EXPECT_EQ(st.velocity.norm(), 0.0);
  EXPECT_EQ(tr.evaluate(4.5, st), TrajectoryStatus::AfterEnd);
  EXPECT_EQ(st.pose, Pose(q.col(3)));
  EXPECT_EQ(st.acceleration.norm(), 0.0);
  EXPECT_EQ(tr.evaluate(std::nan(""), st), TrajectoryStatus::NonFinite);
  EXPECT_EQ(tr.evaluate(4.0, st), TrajectoryStatus::Ok);
  EXPECT_LT((st.pose - q.col(3)).norm(), 1e-14);
  TrajectoryState empty;
  EXPECT_EQ(Trajectory().evaluate(0, empty), TrajectoryStatus::Empty);
  // Every knot is interpolated; hinted sequential evaluation equals the binary search.
  for (int k = 0; k < 4; ++k) {
    tr.evaluate(t[static_cast<size_t>(k)], st);
    EXPECT_LT((st.pose - q.col(k)).norm(), 1e-14);
  }
  int hint = 0;
  TrajectoryState h;
  for (double x = 0.9; x < 4.2; x += 0.001) {
    tr.evaluate(x, st);
    tr.evaluate(x, h, hint);
    EXPECT_EQ(st.pose, h.pose);
    EXPECT_EQ(st.velocity, h.velocity);
  }
  // C2 at the knots: left and right limits agree.
  for (int k = 1; k < 3; ++k) {
    TrajectoryState l, r;
    tr.evaluate(t[static_cast<size_t>(k)] - 1e-9, l);
    tr.evaluate(t[static_cast<size_t>(k)] + 1e-9, r);
    EXPECT_LT((l.velocity - r.velocity).norm(), 1e-6);
    EXPECT_LT((l.acceleration - r.acceleration).norm(), 1e-5);
  }
}

TEST(Trajectory, ConstructorRejectsBadSamples) {
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(2, 3);
  EXPECT_THROW(Trajectory(MotionPattern::PlanarPoint, {0, 1, 1}, q), Error);
  EXPECT_THROW(Trajectory(MotionPattern::PlanarPoint, {0, 1}, q), Error);
  EXPECT_THROW(Trajectory(MotionPattern::PlanarRigid, {0, 1, 2}, q), Error);
  EXPECT_THROW(Trajectory(MotionPattern::PlanarPoint, {0}, Eigen::MatrixXd::Zero(2, 1)), Error);
  EXPECT_THROW(Trajectory(MotionPattern::PlanarPoint, {0, 1, 2}, q, {}, q), Error);
  Eigen::MatrixXd bad = q;
  bad(1, 2) = std::nan("");
  try {
    Trajectory(MotionPattern::PlanarPoint, {0, 1, 2}, bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("sample 2"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Paths

TEST(Path, MinimumJerkLineClosedForms) {
  // d = 0.1 m in T = 2 s: peak speed 1.875 d/T at T/2, peak acceleration 5.7735 d/T^2.
  const double d = 0.1, T = 2.0;
  Pose a = Pose::Zero(3), b(3);
  b << 0.06, -0.08, 0.2;  // |translation| = 0.1
  const Trajectory tr = buildPath(MotionPattern::PlanarRigid, a, {PathSegment::line(b, T)});
  EXPECT_EQ(tr.size(), 2);  // one exact quintic piece
  TrajectoryState st;
  double vmax = 0, amax = 0;
  for (int i = 0; i <= 20000; ++i) {
    tr.evaluate(T * i / 20000, st);
    vmax = std::max(vmax, st.velocity.head(2).norm());
    amax = std::max(amax, st.acceleration.head(2).norm());
  }
  // Peak acceleration 10/sqrt(3) d/T^2 at tau = (3 - sqrt(3))/6; the grid search lands within
  // the grid spacing of it (a quadratic error of ~1e-8 relative).
  const double aPeak = 10 / std::sqrt(3.0) * d / (T * T);
  EXPECT_NEAR(vmax, 1.875 * d / T, 1e-12);
  EXPECT_LE(amax, aPeak * (1 + 1e-14));
  EXPECT_NEAR(amax, aPeak, 1e-7 * aPeak);
  tr.evaluate(T * (3 - std::sqrt(3.0)) / 6, st);
  EXPECT_NEAR(st.acceleration.head(2).norm(), aPeak, 1e-14);
  tr.evaluate(T / 2, st);
  EXPECT_LT((st.pose - 0.5 * b).norm(), 1e-15);
  for (double t : {0.0, T}) {
    tr.evaluate(t, st);
    EXPECT_LT(st.velocity.norm(), 1e-15);
    EXPECT_LT(st.acceleration.norm(), 1e-14);
  }
  EXPECT_NEAR(arclengthAtKnots(tr).back(), d, 1e-14);
}

TEST(Path, DerivativesMatchFiniteDifferences) {
  // Lines with every law, arcs and dwells: velocity and acceleration against central differences
  // of the evaluated pose (and velocity), away from knots where the acceleration may jump.
  Pose s = Pose::Zero(6), p1(6), p2(6);
  p1 << 0.05, 0.02, -0.03, 0.1, -0.05, 0.2;
  p2 << -0.02, 0.04, 0.01, 0, 0.05, -0.1;
  std::vector<PathSegment> segs = {
      PathSegment::line(p1, 1.5, law(TimeLaw::Type::MinimumJerk)), PathSegment::dwell(0.5),
      PathSegment::arc(Vec3(0, 0, 0.01), Vec3(1, 1, 0.5), 2.0, 2.0,
                       law(TimeLaw::Type::SCurve, 0.3, 0.3)),
      PathSegment::line(p2, 1.2, law(TimeLaw::Type::Trapezoidal, 0.25)),
      PathSegment::arc(Vec3(0.01, 0, 0), Vec3(0, 0, 1), -4.0, 3.0)};
  const Trajectory tr = buildPath(MotionPattern::SpatialRigid, s, segs);
  EXPECT_NEAR(tr.duration(), 8.2, 1e-12);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, tr.duration());
  TrajectoryState st, sp, sm;
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const double t = u(rng), h = 1e-6;
    const auto& T = tr.times();
    const auto it = std::lower_bound(T.begin(), T.end(), t);
    if ((it != T.end() && *it - t < 2 * h) || (it != T.begin() && t - *(it - 1) < 2 * h)) continue;
    tr.evaluate(t, st);
    tr.evaluate(t + h, sp);
    tr.evaluate(t - h, sm);
    EXPECT_LT((st.velocity - (sp.pose - sm.pose) / (2 * h)).norm(), 1e-8) << t;
    EXPECT_LT((st.acceleration - (sp.velocity - sm.velocity) / (2 * h)).norm(), 1e-6) << t;
    ++checked;
  }
  EXPECT_GT(checked, 1500);
  // Each segment starts and ends at rest, the line reaches its target, the dwell holds.
  tr.evaluate(1.5, st);
  EXPECT_LT((st.pose - p1).norm(), 1e-15);
  EXPECT_LT(st.velocity.norm(), 1e-14);
  tr.evaluate(1.8, sp);
  EXPECT_EQ(sp.pose, st.pose);
  tr.evaluate(8.2, st);
  EXPECT_LT(st.velocity.norm(), 1e-12);
}

TEST(Path, ArcGeometry) {
  // A planar arc of radius 0.1 m about (0.05, 0), 270 degrees: every point at the radius, the
  // arclength r * angle, the velocity tangent, the end point the rotated start.
  Pose s(2);
  s << 0.15, 0;
  const double angle = 1.5 * kPi;
  const Trajectory tr = buildPath(MotionPattern::PlanarPoint, s,
                                  {PathSegment::arc(Vec3(0.05, 0, 0), Vec3(0, 0, 1), angle, 3.0)});
  TrajectoryState st;
  const double cx = 0.05, cy = 0;
  for (double t = 0; t <= 3.0; t += 0.0101) {
    tr.evaluate(t, st);
    const double rx = st.pose[0] - cx, ry = st.pose[1] - cy;
    EXPECT_NEAR(std::hypot(rx, ry), 0.1, 1e-10);
    EXPECT_NEAR(rx * st.velocity[0] + ry * st.velocity[1], 0, 1e-10);
  }
  tr.evaluate(3.0, st);
  EXPECT_LT(std::hypot(st.pose[0] - cx, st.pose[1] - (cy - 0.1)), 1e-14);
  EXPECT_NEAR(arclengthAtKnots(tr).back(), 0.1 * angle, 1e-9);
  EXPECT_NEAR(chordLength(tr, 0, 3, 100000), 0.1 * angle, 1e-8);
  EXPECT_THROW(buildPath(MotionPattern::PlanarPoint, s,
                         {PathSegment::arc(Vec3(0, 0, 0), Vec3(1, 0, 0), 1.0, 1.0)}),
               Error);
  EXPECT_THROW(buildPath(MotionPattern::PlanarPoint, s, {PathSegment::dwell(0)}), Error);
  EXPECT_THROW(buildPath(MotionPattern::PlanarPoint, s, {PathSegment::line(Pose::Zero(3), 1)}),
               Error);
}

// ---------------------------------------------------------------------------------------------
// Arclength and resampling

TEST(Resample, EquidistantInArclength) {
  // A Lissajous-like planar path from samples: 331 points equidistant in arclength, checked with a
  // dense chord sum of the original trajectory between consecutive points.
  std::vector<double> t;
  const int n = 200;
  Eigen::MatrixXd q(3, n);
  for (int k = 0; k < n; ++k) {
    const double x = 6.0 * k / (n - 1);
    t.push_back(x);
    q.col(k) << 0.1 * std::sin(x), 0.05 * std::sin(2 * x), 0.3 * std::cos(x);
  }
  const Trajectory tr(MotionPattern::PlanarRigid, t, q);
  const Trajectory r = resampleByArclength(tr, 331);
  ASSERT_EQ(r.size(), 331);
  const double L = arclengthAtKnots(tr).back();
  EXPECT_NEAR(chordLength(tr, 0, 6, 400000), L, 1e-9);
  EXPECT_NEAR(r.startTime(), 0, 0);
  EXPECT_NEAR(r.endTime(), 6, 0);
  for (int i = 0; i + 1 < 331; ++i) {
    const double a = r.times()[static_cast<size_t>(i)], b = r.times()[static_cast<size_t>(i) + 1];
    EXPECT_NEAR(chordLength(tr, a, b, 2000), L / 330, 1e-9 * L) << i;
  }
  // The resampled states are the original trajectory's.
  TrajectoryState st;
  for (int i = 0; i < 331; i += 17) {
    tr.evaluate(r.times()[static_cast<size_t>(i)], st);
    EXPECT_LT((st.pose - r.poses().col(i)).norm(), 1e-15);
    EXPECT_LT((st.velocity - r.velocities().col(i)).norm(), 1e-15);
  }
  // Orientation counted with a length scale changes where the points fall.
  ArclengthOptions o;
  o.rotation_length = 0.1;
  EXPECT_GT(arclengthAtKnots(tr, o).back(), L);
  EXPECT_THROW(resampleByArclength(tr, 1), Error);
  const Trajectory still =
      buildPath(MotionPattern::PlanarPoint, Pose::Zero(2), {PathSegment::dwell(1)});
  EXPECT_THROW(resampleByArclength(still, 10), Error);
}

TEST(Resample, FixedRate) {
  Pose b(2);
  b << 0.1, 0;
  const Trajectory tr =
      buildPath(MotionPattern::PlanarPoint, Pose::Zero(2), {PathSegment::line(b, 0.3)});
  const Trajectory r = resampleAtRate(tr, 1000);
  ASSERT_EQ(r.size(), 301);
  EXPECT_EQ(r.endTime(), 0.3);
  for (int k = 0; k < 301; k += 10)
    EXPECT_NEAR(r.times()[static_cast<size_t>(k)], k / 1000.0, 1e-15);
  TrajectoryState a, c;
  for (double t = 0; t < 0.3; t += 0.00077) {
    tr.evaluate(t, a);
    r.evaluate(t, c);
    EXPECT_LT((a.pose - c.pose).norm(), 1e-15 + 1e-12);
  }
  const Trajectory r3 = resampleAtRate(tr, 7);  // 0.3 s at 7 Hz: t = 0, 1/7, 2/7
  ASSERT_EQ(r3.size(), 3);
  EXPECT_NEAR(r3.endTime(), 2.0 / 7, 1e-15);
  EXPECT_THROW(resampleAtRate(tr, 0), Error);
  EXPECT_THROW(resampleAtTimes(tr, {0, 0.5}), Error);
  EXPECT_EQ(resampleAtTimes(tr, {0, 0.1, 0.3}).size(), 3);
}

// ---------------------------------------------------------------------------------------------
// Exercise files: CSV and YAML loaders, errors, round trips

namespace {

const std::string kFixtures = std::string(CABLEKIT_TEST_DATA_DIR) + "/exercises";

using test::errorOf;

#define EXPECT_HAS(text, part)                               \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "'" << (text) << "' lacks " << (part)

}  // namespace

TEST(ExerciseFile, CsvInMillimetres) {
  const Trajectory tr = loadTrajectoryFile(kFixtures + "/reach_2t.csv");
  EXPECT_EQ(tr.motion(), MotionPattern::PlanarPoint);
  ASSERT_EQ(tr.size(), 6);
  EXPECT_FALSE(tr.velocitiesGiven());
  EXPECT_EQ(tr.info().name, "reach_2t");
  EXPECT_EQ(tr.info().robot, "sophia3");
  EXPECT_DOUBLE_EQ(tr.endTime(), 2.5);
  EXPECT_DOUBLE_EQ(tr.poses()(0, 2), 0.020);  // 20 mm
  EXPECT_DOUBLE_EQ(tr.poses()(1, 5), 0.010);
  // The same samples written as YAML give the same trajectory.
  const Trajectory ty = loadTrajectoryFile(kFixtures + "/reach_2t.yaml");
  EXPECT_EQ(ty.info().name, "reach_2t_yaml");
  ASSERT_EQ(ty.size(), 6);
  EXPECT_EQ(ty.poses(), tr.poses());
  EXPECT_EQ(ty.velocities(), tr.velocities());
  EXPECT_EQ(ty.accelerations(), tr.accelerations());
}

TEST(ExerciseFile, CsvRatesAndDegrees) {
  // theta in degrees, rates given: 1 deg/s and 90 deg at t = 1 -> pi/2 rad.
  const std::string text =
      "# name: spin\n"
      "t, x, y, theta_deg, x_dot, y_dot, theta_dot_deg\n"
      "0, 0, 0, 0, 0.1, 0, 90\n"
      "1, 0.1, 0, 90, 0.1, 0, 90\n";
  const Trajectory tr = loadTrajectoryCsv(text, "spin.csv");
  EXPECT_EQ(tr.motion(), MotionPattern::PlanarRigid);
  EXPECT_TRUE(tr.velocitiesGiven());
  EXPECT_FALSE(tr.accelerationsGiven());
  EXPECT_NEAR(tr.poses()(2, 1), kPi / 2, 1e-15);
  EXPECT_NEAR(tr.velocities()(2, 0), kPi / 2, 1e-15);
  // Constant rates: a straight line at constant speed (the estimated accelerations are zero).
  TrajectoryState st;
  tr.evaluate(0.3, st);
  EXPECT_NEAR(st.pose[0], 0.03, 1e-15);
  EXPECT_NEAR(st.pose[2], 0.3 * kPi / 2, 1e-14);
  EXPECT_NEAR(st.acceleration.norm(), 0, 1e-13);
}

TEST(ExerciseFile, CsvErrorsNameLineAndColumn) {
  EXPECT_HAS(errorOf([] { loadTrajectoryFile(kFixtures + "/bad_time.csv"); }),
             "bad_time.csv:4:1: column 't': times must increase strictly");
  const std::string e1 = errorOf([] { loadTrajectoryCsv("t,x_mm,y_cm\n0,0,0\n1,1,1\n", "a.csv"); });
  EXPECT_HAS(e1, "a.csv:1:8: column 'y_cm': unknown column");
  EXPECT_HAS(e1, "did you mean 'y_mm'");
  const std::string e2 =
      errorOf([] { loadTrajectoryCsv("t,x_mm,y_mm\n0,0,0\n1, 2 ,abc\n", "b.csv"); });
  EXPECT_HAS(e2, "b.csv:3:7: column 'y_mm': expected a number, got 'abc'");
  const std::string e3 = errorOf([] { loadTrajectoryCsv("t,x,y\n0,0,0\n1,1\n", "c.csv"); });
  EXPECT_HAS(e3, "c.csv:3: expected 3 values (t, x, y), got 2");
  const std::string e4 = errorOf([] { loadTrajectoryCsv("t,x,theta_mm\n0,0,0\n", "d.csv"); });
  EXPECT_HAS(e4, "d.csv:1:5:");
  EXPECT_HAS(e4, "theta is an angle");
  const std::string e5 = errorOf([] { loadTrajectoryCsv("t,x\n0,0\n1,1\n", "e.csv"); });
  EXPECT_HAS(e5, "e.csv:1: header: missing column(s) y");
  const std::string e6 =
      errorOf([] { loadTrajectoryCsv("t,x,y,x_dot\n0,0,0,0\n1,1,1,1\n", "f.csv"); });
  EXPECT_HAS(e6, "velocity columns must cover every coordinate; missing y_dot");
  EXPECT_HAS(errorOf([] { loadTrajectoryCsv("t,x,y\n0,0,0\n", "g.csv"); }),
             "g.csv:1: a trajectory needs at least 2 rows");
  EXPECT_HAS(errorOf([] { loadTrajectoryCsv("# only a comment\n", "h.csv"); }),
             "h.csv: no header row");
  EXPECT_HAS(errorOf([] { loadTrajectoryCsv("t,x,y\n0,0,0\n1,inf,0\n", "i.csv"); }),
             "i.csv:3:3: column 'x': expected a finite number");
  EXPECT_HAS(errorOf([] { loadTrajectoryFile("/nonexistent/ex.csv"); }),
             "/nonexistent/ex.csv: cannot open");
  EXPECT_HAS(errorOf([] { loadTrajectoryFile(kFixtures + "/../CMakeLists.txt"); }),
             "unknown exercise file type");
}

TEST(ExerciseFile, YamlPathOfLinesArcsAndDwells) {
  // Square corner then a quarter arc, by hand: 0 -> (100, 0) mm in 2 s, hold 0.5 s, a quarter
  // turn about (100, 50) mm (radius 50 mm, ccw) in 1.5 s with a trapezoidal law.
  const std::string text = R"(name: corner
motion: planar_point
start_mm_deg: [0, 0]
defaults: {time_law: minimum_jerk}
path:
  - {to_mm_deg: [100, 0], duration: 2, dwell: 0.5}
  - arc: {centre_mm: [100, 50], angle_deg: 90}
    duration: 1.5
    time_law: {type: trapezoidal, accel_fraction: 0.2}
)";
  const Trajectory tr = loadTrajectoryYaml(text, "corner.yaml");
  EXPECT_EQ(tr.info().name, "corner");
  EXPECT_NEAR(tr.duration(), 4.0, 1e-15);
  TrajectoryState st;
  tr.evaluate(1.0, st);  // half-way along the line, at the minimum-jerk peak speed 1.875 d/T
  EXPECT_NEAR(st.pose[0], 0.05, 1e-15);
  EXPECT_NEAR(st.velocity[0], 1.875 * 0.1 / 2, 1e-14);
  tr.evaluate(2.3, st);
  EXPECT_NEAR(st.pose[0], 0.1, 1e-15);
  EXPECT_EQ(st.velocity.norm(), 0.0);
  tr.evaluate(4.0, st);  // (100, 0) turned 90 deg ccw about (100, 50): (150, 50)
  EXPECT_NEAR(st.pose[0], 0.15, 1e-10);
  EXPECT_NEAR(st.pose[1], 0.05, 1e-10);
  // Cruise speed of the trapezoidal law: (pi/2 * 0.05 m / 1.5 s) / (1 - 0.2).
  tr.evaluate(3.25, st);
  EXPECT_NEAR(st.velocity.norm(), kPi / 2 * 0.05 / 1.5 / 0.8, 1e-9);
  // repeat doubles the path.
  const Trajectory r2 = loadTrajectoryYaml(
      "motion: planar_point\nstart: [0, 0]\nrepeat: 2\npath:\n  - {to: [0.1, 0], duration: 1}\n"
      "  - {to: [0, 0], duration: 1}\n",
      "r.yaml");
  EXPECT_NEAR(r2.duration(), 4.0, 1e-15);
  EXPECT_EQ(r2.info().name, "r");
}

TEST(ExerciseFile, YamlErrorsNameLineColumnAndKey) {
  auto err = [](const std::string& text) {
    return errorOf([&] { loadTrajectoryYaml(text, "x.yaml"); });
  };
  const std::string head = "motion: planar_point\nstart: [0, 0]\n";
  EXPECT_HAS(err(head + "path:\n  - {to: [0.1, 0], durration: 1}\n"),
             "x.yaml:4:20: key 'path[0].durration': unknown key (did you mean 'duration'?)");
  EXPECT_HAS(err(head + "path:\n  - {to: [0.1, 0, 0], duration: 1}\n"),
             "x.yaml:4:10: key 'path[0].to': motion pattern 2T has 2 coordinates (x, y), got 3");
  EXPECT_HAS(err(head + "path:\n  - {to: [0.1, 0]}\n"),
             "x.yaml:4:5: key 'path[0].duration': missing");
  EXPECT_HAS(err(head + "path:\n  - {to: [0.1, 0], duration: 1, time_law: minjerk}\n"),
             "unknown time law 'minjerk' (did you mean 'minimum_jerk'?)");
  EXPECT_HAS(err(head + "path:\n  - {to: [0.1, 0], duration: -1}\n"),
             "x.yaml:4:30: key 'path[0].duration': must be > 0 s");
  EXPECT_HAS(err("start: [0, 0]\npath: []\n"), "x.yaml:1:1: key 'motion': missing (required)");
  EXPECT_HAS(err("motion: planar\n"), "x.yaml:1:9: key 'motion': unknown motion pattern 'planar'");
  EXPECT_HAS(err(head + "path:\n  - {to: [0.1, x], duration: 1}\n"),
             "x.yaml:4:16: key 'path[0].to[1]': expected a number, got 'x'");
  EXPECT_HAS(err(head), "key 'samples': missing: give 'samples'");
  EXPECT_HAS(err("motion: planar_point\nsamples:\n  columns: [t, x, y]\n  rows:\n"
                 "    - [0, 0, 0]\n    - [0, 1, 1]\n"),
             "x.yaml:6:8: key 'samples.rows[1][0]': times must increase strictly");
  EXPECT_HAS(
      err("motion: planar_rigid\nsamples:\n  columns: [t, x, y]\n  rows: []\n"),
      "x.yaml:3:12: key 'samples.columns': the columns (x, y) are those of motion pattern 2T");
  EXPECT_HAS(err("motion: [1\n"), "x.yaml:2:1: not valid YAML");
  EXPECT_HAS(err(""), "x.yaml: the file is empty");
}

TEST(ExerciseFile, CsvRoundTrip) {
  // Written in mm/deg with shortest round-trip numbers and read back: equal to a few ulps.
  Pose s = Pose::Zero(3), p(3);
  p << 0.0123, -0.0456, 0.3;
  const Trajectory tr = buildPath(
      MotionPattern::PlanarRigid, s,
      {PathSegment::line(p, 1.3), PathSegment::arc(Vec3(0, 0, 0), Vec3(0, 0, 1), 1.0, 0.7)});
  for (bool mmDeg : {true, false}) {
    std::ostringstream out;
    CsvWriteOptions o;
    o.mm_deg = mmDeg;
    writeTrajectoryCsv(tr, out, o);
    const Trajectory back = loadTrajectoryCsv(out.str(), "rt.csv");
    ASSERT_EQ(back.size(), tr.size());
    EXPECT_TRUE(back.velocitiesGiven() && back.accelerationsGiven());
    EXPECT_EQ(back.times(), tr.times());
    EXPECT_LT((back.poses() - tr.poses()).cwiseAbs().maxCoeff(), 1e-16);
    EXPECT_LT((back.velocities() - tr.velocities()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((back.accelerations() - tr.accelerations()).cwiseAbs().maxCoeff(), 1e-14);
  }
}

// ---------------------------------------------------------------------------------------------
// Built-in exercises against the seeds' numbers

TEST(Exercises, BuiltinNames) {
  const std::vector<std::string> expected = {
      "cube2_elbow_flexion",    "cube2_frontal_circle", "cube2_horizontal_abduction",
      "cube2_shoulder_flexion", "ennaiem_figure8",      "polygon_sophia3"};
  EXPECT_EQ(builtinExerciseNames(), expected);
  EXPECT_HAS(errorOf([] { builtinExercisePath("figure8"); }), "did you mean");
  EXPECT_HAS(errorOf([] { loadTrajectory("polygon_sophia"); }), "did you mean 'polygon_sophia3'");
}

TEST(Exercises, EnnaiemFigureEight) {
  // Ennaiem Fig. 4: 331 equidistant points, start = end ("+"); Fig. 10: Phi from -13 to 24 deg.
  const Trajectory tr = loadTrajectory("ennaiem_figure8");
  EXPECT_EQ(tr.motion(), MotionPattern::PlanarRigid);
  ASSERT_EQ(tr.size(), 331);
  EXPECT_EQ(tr.info().robot, "ennaiem");
  EXPECT_TRUE(tr.velocitiesGiven() && tr.accelerationsGiven());
  const Eigen::MatrixXd& q = tr.poses();
  EXPECT_LT((q.col(0) - q.col(330)).norm(), 1e-12);
  const double deg = kPi / 180;
  // u = pi/2 and 3 pi/2 (the extremes) fall between samples 82 and 83 (L/4 = 82.5 steps): the
  // samples come within 1 - cos(pi/330 * ...) of the range, the interpolated path reaches it.
  EXPECT_GE(q.row(2).minCoeff(), -13 * deg - 1e-12);
  EXPECT_LE(q.row(2).maxCoeff(), 24 * deg + 1e-12);
  EXPECT_NEAR(q.row(2).minCoeff(), -13 * deg, 1e-3 * deg);
  EXPECT_NEAR(q.row(2).maxCoeff(), 24 * deg, 1e-3 * deg);
  const TrajectorySummary sm = summarize(tr, 10000);
  EXPECT_NEAR(sm.min[2], -13 * deg, 1e-6 * deg);
  EXPECT_NEAR(sm.max[2], 24 * deg, 1e-6 * deg);
  // Extent 105 x 205 mm about (37.5, -12.5) mm (docs/exercises.md), inside the robot's box.
  EXPECT_NEAR(sm.min[0], -0.015, 1e-8);
  EXPECT_NEAR(sm.max[0], 0.090, 1e-8);
  EXPECT_NEAR(sm.min[1], -0.115, 1e-8);
  EXPECT_NEAR(sm.max[1], 0.090, 1e-8);
  // Independent length of the Gerono lemniscate x = (w/2) sin 2u, y = (h/2) sin u: a polyline of
  // 2e6 chords; the 330 steps between samples are equal to it / 330 (chord vs arc < 1e-6 m).
  double L = 0;
  {
    const int n = 2000000;
    double px = 0, py = 0;
    for (int k = 1; k <= n; ++k) {
      const double u = 2 * kPi * k / n;
      const double x = 0.0525 * std::sin(2 * u), y = 0.1025 * std::sin(u);
      L += std::hypot(x - px, y - py);
      px = x, py = y;
    }
  }
  EXPECT_NEAR(sm.path_length, L, 1e-9);
  for (int i = 0; i < 330; ++i)
    EXPECT_NEAR((q.col(i + 1) - q.col(i)).head(2).norm(), L / 330, 2e-6) << i;
  // 15 s with a minimum-jerk arclength: peak speed 1.875 L / T at T / 2 (the crossing point).
  EXPECT_NEAR(tr.duration(), 15.0, 1e-12);
  EXPECT_NEAR(sm.peak_speed, 1.875 * L / 15, 1e-6);
  TrajectoryState st;
  tr.evaluate(7.5, st);
  EXPECT_NEAR(st.pose[0], 0.0375, 1e-9);
  EXPECT_NEAR(st.pose[1], -0.0125, 1e-9);
  // The file is the generator's output with its documented defaults (12 significant digits).
  const Trajectory gen = figureEight();
  ASSERT_EQ(gen.size(), 331);
  EXPECT_LT((gen.poses() - q).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((gen.velocities() - tr.velocities()).cwiseAbs().maxCoeff(), 1e-12);
  for (int i = 0; i < 331; ++i)
    EXPECT_NEAR(gen.times()[static_cast<size_t>(i)], tr.times()[static_cast<size_t>(i)], 1e-10);
  // Feasible on the Ennaiem robot I*: inside its box, tensions within [0.5, 15] N.
  const ExerciseCheck c = checkExercise(loadRobot("ennaiem"), tr);
  EXPECT_TRUE(c.ok()) << c.outside_workspace << " " << c.first_outside_coordinate << " "
                      << c.ik_failures << " " << c.tension_failures;
}

TEST(Exercises, PolygonReachingSophia3) {
  // Thesis 5.6.4: straight segments between the vertices of a regular polygon, each new target the
  // far end of a side adjacent to the vertex just reached.
  const Trajectory tr = loadTrajectory("polygon_sophia3");
  EXPECT_EQ(tr.motion(), MotionPattern::PlanarPoint);
  EXPECT_EQ(tr.info().robot, "sophia3");
  // 8 movements of 2.4 s and 7 holds of 1 s.
  EXPECT_NEAR(tr.duration(), 8 * 2.4 + 7 * 1.0, 1e-12);
  // Each movement is 100 mm (hexagon side = circumradius), as the 5.7 reaching path.
  const TrajectorySummary sm = summarize(tr, 1000);
  EXPECT_NEAR(sm.path_length, 0.8, 1e-12);
  EXPECT_NEAR(sm.peak_speed, 1.875 * 0.1 / 2.4, 1e-9);
  EXPECT_NEAR(sm.max[0], 0.1 * std::sqrt(3.0) / 2, 1e-15);
  EXPECT_NEAR(sm.min[1], -0.1, 1e-15);
  // Every target on the 100 mm circle, at rest, consecutive targets adjacent vertices.
  TrajectoryState st;
  double prevAngle = 0;
  for (int m = 0; m < 7; ++m) {
    tr.evaluate(2.4 + m * 3.4, st);
    EXPECT_NEAR(st.pose.norm(), 0.1, 1e-15) << m;
    EXPECT_EQ(st.velocity.norm(), 0.0);
    const double a = std::atan2(st.pose[1], st.pose[0]);
    if (m == 0) {
      EXPECT_NEAR(a, kPi / 2, 1e-15);
    } else {
      EXPECT_NEAR(std::remainder(a - prevAngle, 2 * kPi), kPi / 3, 1e-12) << m;
    }
    prevAngle = a;
  }
  tr.evaluate(tr.endTime(), st);
  EXPECT_LT(st.pose.norm(), 1e-15);
  // The generator builds the same exercise from its defaults.
  const Trajectory gen = polygonReaching();
  ASSERT_EQ(gen.size(), tr.size());
  EXPECT_LT((gen.poses() - tr.poses()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(gen.times(), tr.times());
  const ExerciseCheck c = checkExercise(loadRobot("sophia3"), tr);
  EXPECT_TRUE(c.ok()) << c.outside_workspace << " " << c.ik_failures << " " << c.tension_failures;
}

TEST(Exercises, PolygonTargetRules) {
  // Around: every side in turn; BackAndForth: the same side; Random: always an adjacent vertex.
  PolygonReachingOptions o;
  o.sides = 5;
  o.moves = 6;
  EXPECT_EQ(polygonTargets(o), (std::vector<int>{0, 1, 2, 3, 4, 0, 1}));
  o.counter_clockwise = false;
  EXPECT_EQ(polygonTargets(o), (std::vector<int>{0, 4, 3, 2, 1, 0, 4}));
  o.order = PolygonOrder::BackAndForth;
  EXPECT_EQ(polygonTargets(o), (std::vector<int>{0, 4, 0, 4, 0, 4, 0}));
  o.order = PolygonOrder::Random;
  o.moves = 200;
  const auto seq = polygonTargets(o);
  int ccw = 0;
  for (size_t i = 1; i < seq.size(); ++i) {
    const int step = ((seq[i] - seq[i - 1]) % 5 + 5) % 5;
    EXPECT_TRUE(step == 1 || step == 4);
    ccw += step == 1;
  }
  EXPECT_GT(ccw, 60);
  EXPECT_LT(ccw, 140);
  o.radius = 0.05;
  o.sides = 4;
  o.first_angle = 0;
  const Pose v1 = polygonVertex(o, 1);
  EXPECT_NEAR(v1[0], 0, 1e-17);
  EXPECT_NEAR(v1[1], 0.05, 1e-17);
  o.sides = 2;
  EXPECT_THROW(polygonReaching(o), Error);
}

TEST(Exercises, Cube2ProgrammedExercises) {
  // CUBE^2 Sec. 6: four programmed exercises, each starting and ending at home; the shapes are
  // defined in docs/exercises.md. Home is the zero pose of data/robots/cube2.yaml.
  const RobotModel cube2 = loadRobot("cube2");
  const double deg = kPi / 180;
  struct Case {
    std::string name;
    int axis;         // coordinate of the largest excursion
    double extreme;   // its value (m), from the geometry in the file's comment
    double duration;  // s
  };
  const std::vector<Case> cases = {
      {"cube2_shoulder_flexion", 0, 0.070, 3 * (2 + 1 + 2 + 0.5)},
      {"cube2_horizontal_abduction", 1, -0.5 * std::sin(8 * deg), 2 * (2 + 1 + 3.5 + 1 + 2 + 0.5)},
      {"cube2_elbow_flexion", 2, 0.25 * std::sin(16 * deg), 3 * (2 + 1 + 2 + 0.5)},
      {"cube2_frontal_circle", 2, -0.050, 1.5 + 0.5 + 16 + 0.5 + 1.5},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.name);
    const Trajectory tr = loadTrajectory(k.name);
    EXPECT_EQ(tr.motion(), MotionPattern::SpatialRigid);
    EXPECT_EQ(tr.info().robot, "cube2");
    EXPECT_NEAR(tr.duration(), k.duration, 1e-12);
    TrajectoryState st;
    for (double t : {tr.startTime(), tr.endTime()}) {
      tr.evaluate(t, st);
      EXPECT_LT(st.pose.norm(), 1e-12);
      EXPECT_LT(st.velocity.norm(), 1e-12);
    }
    const TrajectorySummary sm = summarize(tr, 1000);
    const double ext = k.extreme > 0 ? sm.max[k.axis] : sm.min[k.axis];
    EXPECT_NEAR(ext, k.extreme, 1e-6);
    // The wristband keeps its orientation.
    EXPECT_EQ(sm.peak_velocity.tail(3).norm(), 0.0);
    const ExerciseCheck c = checkExercise(cube2, tr);
    EXPECT_TRUE(c.ok()) << c.outside_workspace << " " << c.first_outside_coordinate << " "
                        << c.ik_failures << " " << c.tension_failures;
  }
  // Frontal circle: during the turns the hand stays 50 mm from home in the y-z plane.
  const Trajectory fc = loadTrajectory("cube2_frontal_circle");
  TrajectoryState st;
  for (double t = 2.0; t <= 18.0; t += 0.01) {
    fc.evaluate(t, st);
    EXPECT_NEAR(st.pose.head(3).norm(), 0.05, 1e-9);
    EXPECT_NEAR(st.pose[0], 0, 1e-15);
  }
}

TEST(Exercises, DocsYamlExampleLoads) {
  // The example of docs/exercises.md, "YAML files", works as written: line 2 s + hold 0.5 s,
  // hold 1 s, arc 1.5 s; (40, 0) mm turned 90 deg about (40, 50) mm ends at (90, 50) mm, inside
  // the Sophia-3 box.
  std::ifstream in(std::string(CABLEKIT_TEST_DATA_DIR) + "/../docs/exercises.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string md = ss.str();
  const size_t h = md.find("## YAML files");
  ASSERT_NE(h, std::string::npos);
  const size_t b = md.find("```yaml\n", h), e = md.find("```", b + 8);
  ASSERT_NE(b, std::string::npos);
  const Trajectory tr = loadTrajectoryYaml(md.substr(b + 8, e - b - 8), "exercises.md");
  EXPECT_EQ(tr.info().name, "corner");
  EXPECT_NEAR(tr.duration(), 5.0, 1e-12);
  TrajectoryState st;
  tr.evaluate(tr.endTime(), st);
  EXPECT_NEAR(st.pose[0], 0.09, 1e-10);
  EXPECT_NEAR(st.pose[1], 0.05, 1e-10);
  const ExerciseCheck c = checkExercise(loadRobot("sophia3"), tr);
  EXPECT_TRUE(c.ok());
}
