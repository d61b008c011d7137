// Elliptical force tunnel and straight virtual wall (force_field.hpp, docs/control.md).
#include "cablekit/control/force_field.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cablekit/error.hpp"

namespace cablekit {

namespace {

bool finite(double v) {
  return std::isfinite(v);
}

std::string joined(std::ostringstream& e) {
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

}  // namespace

const char* toString(FieldStatus s) {
  switch (s) {
    case FieldStatus::Free:
      return "free";
    case FieldStatus::Wall:
      return "wall";
    case FieldStatus::Completed:
      return "completed";
    case FieldStatus::NotStarted:
      return "not started";
    case FieldStatus::NonFinite:
      return "non-finite input";
  }
  return "unknown";
}

std::string ForceTunnelParameters::validate() const {
  std::ostringstream e;
  if (!(finite(wall_stiffness) && wall_stiffness >= 0))
    e << "wall_stiffness must be finite and >= 0 (N/m); ";
  if (!(finite(time) && time > 0)) e << "time must be finite and > 0 (s); ";
  if (!(finite(delay1) && delay1 > 0 && delay1 <= time))
    e << "delay1 must satisfy 0 < delay1 <= time (s), got " << delay1 << "; ";
  if (!(finite(delay2) && delay2 >= 0 && delay2 < time))
    e << "delay2 must satisfy 0 <= delay2 < time (s), got " << delay2 << "; ";
  if (!(finite(r) && r > 0)) e << "r must be finite and > 0 (m); ";
  if (!(finite(early_reach_distortion) && early_reach_distortion >= 1))
    e << "early_reach_distortion must be finite and >= 1; ";
  if (!(finite(reach_radius) && reach_radius >= 0)) e << "reach_radius must be >= 0 (m); ";
  return joined(e);
}

EllipticalForceTunnel::EllipticalForceTunnel(const ForceTunnelParameters& parameters)
    : p_(parameters) {
  if (const std::string e = p_.validate(); !e.empty())
    throw Error("elliptical force tunnel parameters: " + e);
}

void EllipticalForceTunnel::startTask(const Vec2& start, const Vec2& target) noexcept {
  if (!start.allFinite() || !target.allFinite()) {
    started_ = false;
    return;
  }
  start_ = start, target_ = target;
  et_ = 0.0, M_ = 1.0;
  started_ = true;
}

void EllipticalForceTunnel::setTimeDistortion(double M) noexcept {
  if (std::isfinite(M) && M > 0) M_ = M;
}

void EllipticalForceTunnel::foci(double et, Vec2& p_i, Vec2& p_f) const noexcept {
  const Vec2 d = target_ - start_;
  // (5.30a), (5.32a): P_f reaches the target at delay1.
  p_f = et < p_.delay1 ? Vec2(start_ + d * (et / p_.delay1)) : target_;
  // (5.30b), (5.32b): P_i leaves at delay2 and reaches the target at `time` (held there after).
  if (et < p_.delay2)
    p_i = start_;
  else if (et < p_.time)
    p_i = start_ + d * ((et - p_.delay2) / (p_.time - p_.delay2));
  else
    p_i = target_;
}

Ellipse EllipticalForceTunnel::ellipse() const noexcept {
  Vec2 pi, pf;
  foci(et_, pi, pf);
  return Ellipse::fromFoci(pi, pf, p_.r);
}

FieldStatus EllipticalForceTunnel::update(double dt, const Vec2& p, FieldOutput& out) noexcept {
  out = FieldOutput{};
  if (!std::isfinite(dt) || dt < 0 || !p.allFinite()) return FieldStatus::NonFinite;
  if (!started_) return FieldStatus::NotStarted;
  if (et_ < p_.time && (p - target_).norm() <= p_.reach_radius && M_ < p_.early_reach_distortion)
    M_ = p_.early_reach_distortion;  // reached early: P_i hurries to the goal (5.31)
  et_ += M_ * dt;                    // (5.31) et = M t, integrated
  const EllipseFoot f = nearestPointOnEllipse(ellipse(), p);
  out.foot = f.point;
  FieldStatus s = FieldStatus::Free;
  if (!f.inside && f.distance > 0) {
    out.distance = f.distance;
    out.force = p_.wall_stiffness * (f.point - p);  // elastic wall: k d toward the ellipse
    s = FieldStatus::Wall;
  }
  return et_ >= p_.time ? FieldStatus::Completed : s;
}

std::string VirtualWall::validate() const {
  std::ostringstream e;
  if (!point.allFinite()) e << "point must be finite; ";
  if (!finite(angle)) e << "angle must be finite (rad); ";
  if (!(finite(stiffness) && stiffness >= 0)) e << "stiffness must be finite and >= 0 (N/m); ";
  if (!(finite(damping) && damping >= 0)) e << "damping must be finite and >= 0 (N s/m); ";
  return joined(e);
}

Vec2 VirtualWall::outwardNormal() const noexcept {
  const Vec2 left(-std::sin(angle), std::cos(angle));  // left of the direction (cos, sin)
  return solid_on_left ? Vec2(-left) : left;
}

FieldStatus VirtualWall::evaluate(const Vec2& p, const Vec2& v, FieldOutput& out) const noexcept {
  out = FieldOutput{};
  if (!p.allFinite() || !v.allFinite()) return FieldStatus::NonFinite;
  const Vec2 n = outwardNormal();
  const double depth = -n.dot(p - point);  // > 0 inside the wall
  out.foot = p + std::max(depth, 0.0) * n;
  if (!(depth > 0)) return FieldStatus::Free;
  out.distance = depth;
  out.force = std::max(0.0, stiffness * depth - damping * n.dot(v)) * n;  // never pulls in
  return FieldStatus::Wall;
}

}  // namespace cablekit
