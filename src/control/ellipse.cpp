// Point-to-ellipse distance (ellipse.hpp, docs/control.md "Distance to an ellipse").
#include "cablekit/control/ellipse.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace cablekit {

namespace {

/// Foot point in the canonical frame for a query (u, v) with u, v >= 0 and a >= b > 0.
Vec2 canonicalFoot(double a, double b, double u, double v, int& iterations) noexcept {
  iterations = 0;
  if (v == 0.0) {
    // On the major axis: inside and close to the centre the nearest points are off the axis
    // (x = a^2 u / (a^2 - b^2)), otherwise the vertex (a, 0).
    const double lim = (a * a - b * b) / a;
    if (u < lim) {
      const double x = a * a * u / (a * a - b * b);
      const double q = x / a;
      return {x, b * std::sqrt(std::max(0.0, 1.0 - q * q))};
    }
    return {a, 0.0};
  }
  if (u == 0.0) return {0.0, b};
  // With s = t + b^2 (t the Lagrange multiplier) the foot is (a^2 u / (s + a^2 - b^2), b^2 v / s)
  // and s is the root of F(s) = (a u / (s + a^2 - b^2))^2 + (b v / s)^2 - 1, convex and
  // decreasing on s > 0, bracketed by F(b v) >= 0 >= F(|(a u, b v)|). Working in s rather than t
  // keeps full relative precision when the query is near the major axis (s -> 0).
  const double au = a * u, bv = b * v, d2 = (a - b) * (a + b);
  double lo = bv, hi = std::hypot(au, bv);
  // Safeguarded Newton (bisect when the Newton step leaves the bracket or does not halve it).
  double t = 0.5 * (lo + hi), dx = hi - lo, dx_old = dx;
  constexpr double eps = std::numeric_limits<double>::epsilon();
  for (; iterations < 100; ++iterations) {
    const double ga = au / (t + d2), gb = bv / t;
    const double F = ga * ga + gb * gb - 1.0;
    if (F == 0.0) break;
    (F > 0 ? lo : hi) = t;
    const double dF = -2.0 * (ga * ga / (t + d2) + gb * gb / t);
    const bool outside = ((t - hi) * dF - F) * ((t - lo) * dF - F) > 0;
    if (outside || std::abs(2.0 * F) > std::abs(dx_old * dF)) {
      dx_old = dx;
      dx = 0.5 * (hi - lo);
      t = lo + dx;
    } else {
      dx_old = dx;
      dx = F / dF;
      t -= dx;
    }
    if (std::abs(dx) <= 2 * eps * t || hi - lo <= 2 * eps * hi) break;
  }
  return {a * a * u / (t + d2), b * b * v / t};
}

/// Query p in the ellipse's frame (x along the major axis).
Vec2 toLocal(const Ellipse& e, const Vec2& p) noexcept {
  const Vec2 d = p - e.centre;
  return {d.dot(e.major_axis), -e.major_axis.y() * d.x() + e.major_axis.x() * d.y()};
}

Vec2 toGlobal(const Ellipse& e, const Vec2& q) noexcept {
  const Vec2& m = e.major_axis;
  return e.centre + q.x() * m + q.y() * Vec2(-m.y(), m.x());
}

EllipseFoot finish(const Ellipse& e, const Vec2& p, const Vec2& local_foot, bool inside,
                   int iterations) noexcept {
  EllipseFoot r;
  r.point = toGlobal(e, local_foot);
  r.distance = (p - r.point).norm();
  r.inside = inside;
  r.iterations = iterations;
  return r;
}

bool strictlyInside(double a, double b, const Vec2& q) noexcept {
  if (!(b > 0)) return false;
  const double x = q.x() / a, y = q.y() / b;
  return x * x + y * y < 1.0;
}

}  // namespace

Ellipse Ellipse::fromFoci(const Vec2& p_i, const Vec2& p_f, double r) noexcept {
  Ellipse e;
  const Vec2 d = p_f - p_i;
  const double c = 0.5 * d.norm();
  e.centre = 0.5 * (p_i + p_f);
  e.a = r + c;                         // thesis 5.6.4
  e.b = std::sqrt(r * r + 2 * r * c);  // sqrt(a^2 - c^2)
  e.major_axis = c > 0 ? Vec2(d / (2 * c)) : Vec2(Vec2::UnitX());
  return e;
}

EllipseFoot nearestPointOnEllipse(const Ellipse& e, const Vec2& p) noexcept {
  const Vec2 q = toLocal(e, p);
  const double a = e.a, b = e.b;
  const bool inside = strictlyInside(a, b, q);
  if (!(a > 0)) return finish(e, p, Vec2::Zero(), false, 0);
  if (!(b > 0)) {  // a segment [-a, a] on the x axis
    return finish(e, p, Vec2(std::clamp(q.x(), -a, a), 0.0), false, 0);
  }
  const double u = std::abs(q.x()), v = std::abs(q.y());
  Vec2 f;
  int it = 0;
  if (a == b) {  // circle: radial projection
    const double n = std::hypot(u, v);
    f = n > 0 ? Vec2(a * u / n, a * v / n) : Vec2(a, 0.0);
  } else {
    f = canonicalFoot(a, b, u, v, it);
  }
  f.x() = std::copysign(f.x(), q.x());
  f.y() = std::copysign(f.y(), q.y());
  return finish(e, p, f, inside, it);
}

EllipseFoot thesisPointOnEllipse(const Ellipse& e, const Vec2& p) noexcept {
  const Vec2 q = toLocal(e, p);
  // (5.35)-(5.38): A sin(phi) + B cos(phi) = 0 with A = 2 a x_P, B = -2 b y_P.
  const double A = 2 * e.a * q.x(), B = -2 * e.b * q.y();
  const double gamma = std::atan2(A, B);
  Vec2 best = Vec2::Zero();
  double dbest = std::numeric_limits<double>::infinity();
  for (const double phi : {gamma + std::numbers::pi / 2, gamma + 3 * std::numbers::pi / 2}) {
    const Vec2 x(e.a * std::cos(phi), e.b * std::sin(phi));  // (5.33)
    const double d = (x - q).norm();                         // (5.34)
    if (d < dbest) dbest = d, best = x;
  }
  return finish(e, p, best, strictlyInside(e.a, e.b, q), 0);
}

}  // namespace cablekit
