// Point-to-ellipse distance against brute-force sampling, the optimality conditions and closed
// forms; the thesis' (5.35)-(5.38) shown exact for circles only.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "cablekit/control/ellipse.hpp"

using namespace cablekit;

namespace {

/// Smallest distance from p to the ellipse by dense sampling of the parameter and a golden-
/// section refinement around the best sample (independent of the root finder).
double bruteForceDistance(const Ellipse& e, const Vec2& p) {
  const Vec2 m = e.major_axis, n(-m.y(), m.x());
  auto dist = [&](double phi) {
    const Vec2 x = e.centre + e.a * std::cos(phi) * m + e.b * std::sin(phi) * n;  // (5.33)
    return (x - p).norm();                                                        // (5.34)
  };
  const int N = 20000;
  double best = 1e300;
  int k_best = 0;
  for (int k = 0; k < N; ++k) {
    const double d = dist(2 * std::numbers::pi * k / N);
    if (d < best) best = d, k_best = k;
  }
  double lo = 2 * std::numbers::pi * (k_best - 1) / N, hi = 2 * std::numbers::pi * (k_best + 1) / N;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 100; ++it) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (dist(x1) < dist(x2))
      hi = x2;
    else
      lo = x1;
  }
  return std::min(best, dist(0.5 * (lo + hi)));
}

Ellipse makeEllipse(const Vec2& c, double a, double b, double angle) {
  Ellipse e;
  e.centre = c, e.a = a, e.b = b, e.major_axis = Vec2(std::cos(angle), std::sin(angle));
  return e;
}

}  // namespace

TEST(ControlEllipse, MatchesBruteForceOnRandomEllipsesAndPoints) {
  std::mt19937_64 rng(20260501);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0;
  int maxIterations = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double a = 0.01 + 0.3 * u(rng);
    const double b = a * (trial % 10 == 0 ? 0.02 : 0.05 + 0.95 * u(rng));
    const Ellipse e =
        makeEllipse(Vec2(u(rng) - 0.5, u(rng) - 0.5), a, b, 2 * std::numbers::pi * u(rng));
    const Vec2 m = e.major_axis, n(-m.y(), m.x());
    // Points inside (near the centre, where the foot leaves the axis) and outside.
    const double sx = (trial % 3 == 0 ? 0.5 : 2.5) * a, sy = (trial % 3 == 0 ? 0.5 : 2.5) * a;
    const double off = trial % 7 == 0 ? 1e-9 : 1.0;  // some queries hug the major axis
    const Vec2 p = e.centre + (2 * u(rng) - 1) * sx * m + off * (2 * u(rng) - 1) * sy * n;
    const EllipseFoot f = nearestPointOnEllipse(e, p);
    const double ref = bruteForceDistance(e, p);
    worst = std::max(worst, std::abs(f.distance - ref) / a);
    maxIterations = std::max(maxIterations, f.iterations);
    // The foot lies on the ellipse and p - foot is along its normal (x/a^2, y/b^2).
    const Vec2 q = f.point - e.centre;
    const double x = q.dot(m), y = q.dot(n);
    EXPECT_NEAR(x * x / (a * a) + y * y / (b * b), 1.0, 1e-12) << trial;
    const Vec2 normal = (x / (a * a)) * m + (y / (b * b)) * n;
    const Vec2 r = p - f.point;
    if (r.norm() > 1e-9 * a) {
      EXPECT_NEAR(std::abs(normal.normalized().dot(r.normalized())), 1.0, 1e-9) << trial;
    }
    const double inside =
        std::pow((p - e.centre).dot(m) / a, 2) + std::pow((p - e.centre).dot(n) / b, 2);
    EXPECT_EQ(f.inside, inside < 1.0) << trial;
  }
  EXPECT_LT(worst, 1e-9);  // relative to a; the sampling reference is good to ~1e-12
  EXPECT_LE(maxIterations, 100);
}

TEST(ControlEllipse, DegenerateQueriesHaveClosedForms) {
  const Ellipse e = makeEllipse(Vec2(0.1, -0.2), 0.2, 0.1, 0.3);
  const Vec2 m = e.major_axis, n(-m.y(), m.x());
  // Centre: the nearest points are the ends of the minor axis, distance b.
  EXPECT_NEAR(nearestPointOnEllipse(e, e.centre).distance, 0.1, 1e-15);
  // On the major axis inside, |u| < (a^2 - b^2)/a: foot at x = a^2 u / (a^2 - b^2), off the axis;
  // distance^2 = b^2 (1 - u^2 / (a^2 - b^2)) (evolute region).
  const double u = 0.05, a = 0.2, b = 0.1;
  const double d = b * std::sqrt(1 - u * u / (a * a - b * b));
  EXPECT_NEAR(nearestPointOnEllipse(e, e.centre + u * m).distance, d, 1e-14);
  // Just off the axis (1e-17 m, which the local frame produces anyway): the same, no cancellation.
  EXPECT_NEAR(nearestPointOnEllipse(e, e.centre + u * m + 1e-17 * n).distance, d, 1e-14);
  EXPECT_NEAR(nearestPointOnEllipse(e, e.centre + u * m - 1e-300 * n).distance, d, 1e-14);
  // On the major axis beyond the evolute: the vertex.
  EXPECT_NEAR(nearestPointOnEllipse(e, e.centre + 0.18 * m).distance, 0.02, 1e-14);
  EXPECT_NEAR(nearestPointOnEllipse(e, e.centre - 0.5 * m).distance, 0.3, 1e-14);
  // On the minor axis: the co-vertex.
  EXPECT_NEAR(nearestPointOnEllipse(e, e.centre + 0.3 * n).distance, 0.2, 1e-14);
  // A circle: | |p - c| - r |.
  const Ellipse c = makeEllipse(Vec2(1, 2), 0.05, 0.05, 0);
  EXPECT_NEAR(nearestPointOnEllipse(c, Vec2(1.03, 2.04)).distance, 0.0, 1e-15);
  EXPECT_NEAR(nearestPointOnEllipse(c, Vec2(1.06, 2.08)).distance, 0.05, 1e-15);
  // A flat ellipse (b = 0) is the segment.
  const Ellipse s = makeEllipse(Vec2(0, 0), 0.1, 0.0, 0);
  EXPECT_NEAR(nearestPointOnEllipse(s, Vec2(0.05, 0.03)).distance, 0.03, 1e-15);
  EXPECT_NEAR(nearestPointOnEllipse(s, Vec2(0.13, 0.04)).distance, 0.05, 1e-15);
}

TEST(ControlEllipse, FromFociGivesTheTunnelOfFig512) {
  const Vec2 pi(0.01, 0.02), pf(0.09, -0.04);
  const double r = 0.02, c = 0.05;  // |pf - pi| = 0.1
  const Ellipse e = Ellipse::fromFoci(pi, pf, r);
  EXPECT_NEAR(e.a, r + c, 1e-15);
  EXPECT_NEAR(e.b, std::sqrt((r + c) * (r + c) - c * c), 1e-15);
  // Every point of the ellipse has distance sum 2a to the foci; the rear vertex is r behind P_i.
  const Vec2 m = e.major_axis, n(-m.y(), m.x());
  for (double phi = 0; phi < 6.3; phi += 0.7) {
    const Vec2 x = e.centre + e.a * std::cos(phi) * m + e.b * std::sin(phi) * n;
    EXPECT_NEAR((x - pi).norm() + (x - pf).norm(), 2 * e.a, 1e-14);
  }
  EXPECT_NEAR((e.centre - e.a * m - pi).norm(), r, 1e-15);
  // Coincident foci: the circle of radius r.
  const Ellipse o = Ellipse::fromFoci(pi, pi, r);
  EXPECT_DOUBLE_EQ(o.a, r);
  EXPECT_DOUBLE_EQ(o.b, r);
}

TEST(ControlEllipse, ThesisDerivationIsExactOnlyForCircles) {
  // Circle: (5.35)-(5.38) give the exact distance.
  const Ellipse c = makeEllipse(Vec2(0, 0), 0.05, 0.05, 0.4);
  for (const Vec2& p : {Vec2(0.08, 0.01), Vec2(-0.01, 0.02), Vec2(0.3, -0.2)})
    EXPECT_NEAR(thesisPointOnEllipse(c, p).distance, nearestPointOnEllipse(c, p).distance, 1e-15);
  // Ellipse a = 2 b: the thesis' point is on the ellipse but not the nearest one; its d(phi) is
  // not stationary there, because (5.35) drops 2 (b^2 - a^2) sin(phi) cos(phi).
  const Ellipse e = makeEllipse(Vec2(0, 0), 0.1, 0.05, 0.0);
  const Vec2 p(0.08, 0.08);
  const EllipseFoot t = thesisPointOnEllipse(e, p), x = nearestPointOnEllipse(e, p);
  EXPECT_GT(t.distance, x.distance + 1e-3);  // 1 mm worse on a 10 cm ellipse
  EXPECT_NEAR(x.distance, bruteForceDistance(e, p), 1e-12);
  const double phi = std::atan2(t.point.y() / 0.05, t.point.x() / 0.1);
  auto d2 = [&](double f) {
    return std::pow(0.1 * std::cos(f) - p.x(), 2) + std::pow(0.05 * std::sin(f) - p.y(), 2);
  };
  const double slope = (d2(phi + 1e-7) - d2(phi - 1e-7)) / 2e-7;
  const double full = 2 * 0.1 * p.x() * std::sin(phi) - 2 * 0.05 * p.y() * std::cos(phi) +
                      2 * (0.05 * 0.05 - 0.1 * 0.1) * std::sin(phi) * std::cos(phi);
  EXPECT_NEAR(slope, full, 1e-8);    // the correct derivative of (5.34) squared
  EXPECT_GT(std::abs(slope), 1e-3);  // ... which is not zero at the thesis' phi
}
