// Set-up and statistics of the virtual-wall experiment of thesis 5.7 (wall_experiment.hpp).
#include "cablekit/control/wall_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "cablekit/error.hpp"

namespace cablekit {

std::string WallExperiment::validate() const {
  std::ostringstream e;
  if (!from.allFinite() || !to.allFinite()) e << "path ends must be finite; ";
  if (!(std::isfinite(move_time) && move_time > 0)) e << "move_time must be > 0 (s); ";
  if (!(std::isfinite(hold_time) && hold_time >= 0)) e << "hold_time must be >= 0 (s); ";
  if (!(std::isfinite(f_min) && std::isfinite(f_max) && f_min >= 0 && f_max > f_min))
    e << "need 0 <= f_min < f_max (N); ";
  if (!(std::isfinite(hand_stiffness) && hand_stiffness >= 0))
    e << "hand_stiffness must be >= 0 (N/m); ";
  if (!(std::isfinite(hand_damping) && hand_damping >= 0))
    e << "hand_damping must be >= 0 (N s/m); ";
  if (const std::string w = wall.validate(); !w.empty()) e << "wall: " << w << "; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

Vec2 WallExperiment::pathPoint(double t) const noexcept {
  const double tau = std::clamp(t / move_time, 0.0, 1.0);
  const TimeLawValue s = evaluateTimeLaw(TimeLaw{}, tau);  // minimum jerk
  return from + s.s * (to - from);
}

Trajectory WallExperiment::path() const {
  if (const std::string e = validate(); !e.empty()) throw Error("wall experiment: " + e);
  Pose a(2), b(2);
  a << from.x(), from.y();
  b << to.x(), to.y();
  std::vector<PathSegment> segs{PathSegment::line(b, move_time)};
  if (hold_time > 0) segs.push_back(PathSegment::dwell(hold_time));
  Trajectory t = buildPath(MotionPattern::PlanarPoint, a, segs);
  t.setInfo({"wall_5_7", "thesis 5.7 reaching path into the virtual wall",
             "Zanotto thesis 5.7: x2 = (85, 0) mm to x1 = (-15, 0) mm in 4.8 s", "sophia3"});
  return t;
}

Vec2 WallExperiment::handForce(double t, const Vec2& p, const Vec2& v) const noexcept {
  return hand_stiffness * (pathPoint(t) - p) - hand_damping * v;
}

ForceControlOptions WallExperiment::forceOptions(SaturationMode mode, int cables) const {
  ForceControlOptions o;
  o.saturation = mode;
  o.f_min = CableVector::Constant(cables, f_min);
  o.f_max = CableVector::Constant(cables, f_max);
  return o;
}

double angleBetween(const Vec2& a, const Vec2& b) noexcept {
  if (a.squaredNorm() == 0 || b.squaredNorm() == 0) return 0.0;
  const double cross = a.x() * b.y() - a.y() * b.x(), dot = a.x() * b.x() + a.y() * b.y();
  return std::atan2(cross, dot);
}

WallStatistics::WallStatistics(double f_max, double margin, double min_force)
    : f_max_(f_max), margin_(margin), min_force_(min_force) {}

void WallStatistics::add(const WallSample& s) noexcept {
  max_ideal_ = std::max(max_ideal_, s.ideal_max_tension);
  if (s.depth > max_depth_) {
    max_depth_ = s.depth;
    const double n = s.ideal.norm();
    rendered_k_ = n > 0 ? s.applied.dot(s.ideal / n) / s.depth : 0.0;
  }
  if (!(s.ideal.norm() > min_force_)) return;
  ++wall_;
  const double err = angleBetween(s.ideal, s.applied);
  if (s.ideal_max_tension > f_max_ + margin_) {
    ++sat_;
    sum_sat_angle_ += err;
    max_sat_angle_ = std::max(max_sat_angle_, std::abs(err));
    sum_sat_ratio_ += s.applied.norm() / s.ideal.norm();
  } else if (s.ideal_max_tension < f_max_ - margin_) {
    ++unsat_;
    max_unsat_angle_ = std::max(max_unsat_angle_, std::abs(err));
  }
}

}  // namespace cablekit
