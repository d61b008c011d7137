// Exact distance from a point to an ellipse, and the ellipse of the force tunnel from its foci and
// the therapist's radius r (thesis 5.6.4, (5.33)-(5.38) and Fig. 5.12). docs/control.md explains
// why the thesis' (5.35) is exact only for a circle.
#pragma once

#include "cablekit/types.hpp"

namespace cablekit {

/// An ellipse in the plane: centre, semi-axes a >= b >= 0 and the direction of the major axis.
struct Ellipse {
  Vec2 centre = Vec2::Zero();
  double a = 0.0;                   ///< Semi-major axis (m).
  double b = 0.0;                   ///< Semi-minor axis (m).
  Vec2 major_axis = Vec2::UnitX();  ///< Unit direction of the major axis.
  /// Thesis 5.6.4: foci p_i, p_f and radius r: c = |p_f - p_i| / 2, a = r + c, b = sqrt(a^2 - c^2)
  /// (a circle of radius r when the foci coincide).
  static Ellipse fromFoci(const Vec2& p_i, const Vec2& p_f, double r) noexcept;
};

/// The point of an ellipse nearest to a query point.
struct EllipseFoot {
  Vec2 point = Vec2::Zero();  ///< Foot point on the ellipse.
  double distance = 0.0;      ///< |query - point| (m), >= 0.
  bool inside = false;        ///< Query strictly inside the ellipse.
  int iterations = 0;         ///< Newton/bisection iterations of the root search.
};

/// Exact foot point: the root t of (a u / (t + a^2))^2 + (b v / (t + b^2))^2 = 1 (the Lagrange
/// condition of min |X - P|^2 on the ellipse) by Newton safeguarded by bisection on a bracket,
/// with the degenerate cases (on an axis, a = b, b = 0) in closed form. Allocation-free, at most
/// 100 iterations, exact to rounding.
EllipseFoot nearestPointOnEllipse(const Ellipse& e, const Vec2& p) noexcept;

/// The thesis' foot point (5.35)-(5.38): phi with 2 a x_P sin(phi) = 2 b y_P cos(phi), the better
/// of the two roots. Exact only for a circle: (5.35) drops the term 2 (b^2 - a^2) sin cos of the
/// derivative of (5.34). Kept for comparison (tests, docs/control.md), not used by the controllers.
EllipseFoot thesisPointOnEllipse(const Ellipse& e, const Vec2& p) noexcept;

}  // namespace cablekit
