// The patient's hand as a scripted external wrench (docs/dynamics.md, "Patient's hand").
#include "cablekit/dynamics/hand.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <utility>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/inverse.hpp"

namespace cablekit {

namespace {

bool isRotation(MotionPattern m, int k) {
  return k >= translationDof(m);
}

}  // namespace

const char* toString(HandOptions::Type t) {
  switch (t) {
    case HandOptions::Type::None:
      return "none";
    case HandOptions::Type::SpringDamper:
      return "spring_damper";
    case HandOptions::Type::Push:
      return "push";
    case HandOptions::Type::Hold:
      return "hold";
  }
  return "unknown";
}

std::string HandOptions::validate(const RobotModel& model) const {
  const int d = model.dof();
  std::ostringstream e;
  const auto sizeOk = [&](const Pose& v, const char* name, bool required) {
    if (v.size() == 0 && !required) return;
    if (v.size() != d)
      e << name << " needs " << d << " entries (one per pose coordinate of "
        << shortName(model.motion()) << "); ";
    else if (!v.allFinite())
      e << name << " must be finite; ";
  };
  if (!std::isfinite(start_time)) e << "start_time must be finite (s); ";
  if (!(end_time > start_time)) e << "end_time must be after start_time (s); ";
  if (type == Type::Push && !std::isfinite(end_time))
    e << "a push needs a finite end_time (the pulse lasts end_time - start_time); ";
  sizeOk(target, "target", type == Type::SpringDamper);
  sizeOk(stiffness, "stiffness", false);
  sizeOk(damping, "damping", false);
  sizeOk(push, "push", type == Type::Push);
  if (stiffness.size() == d && (stiffness.array() < 0).any()) e << "stiffness must be >= 0; ";
  if (damping.size() == d && (damping.array() < 0).any()) e << "damping must be >= 0; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

void poseError(MotionPattern m, const Pose& target, const Pose& x, Twist& e) noexcept {
  const int d = dof(m);
  if (target.size() != d || x.size() != d) {
    e.resize(0);
    return;
  }
  e.resize(d);
  const int t = translationDof(m);
  e.head(t) = target.head(t) - x.head(t);
  if (m == MotionPattern::PlanarRigid) {
    e[2] = std::remainder(target[2] - x[2], 2 * std::numbers::pi);
  } else if (m == MotionPattern::SpatialRigid || m == MotionPattern::SpatialAxis) {
    const Mat3 R = rotationMatrix(m, x);
    const Eigen::AngleAxisd aa(rotationMatrix(m, target) * R.transpose());
    const Vec3 phi = aa.angle() * aa.axis();  // rotation vector in the frame
    if (m == MotionPattern::SpatialRigid)
      e.tail(3) = phi;
    else
      e[3] = phi.dot(R.col(0)), e[4] = phi.dot(R.col(1));
  }
}

Hand::Hand(const RobotModel& model, HandOptions options)
    : motion_(model.motion()), opt_(std::move(options)) {
  if (const std::string err = opt_.validate(model); !err.empty())
    throw Error("hand for robot '" + model.name() + "': " + err);
  const int d = model.dof();
  const bool hold = opt_.type == HandOptions::Type::Hold;
  if (opt_.stiffness.size() == 0) {
    opt_.stiffness.resize(d);
    for (int k = 0; k < d; ++k)
      opt_.stiffness[k] = (isRotation(motion_, k) ? 0.01 : 1.0) * (hold ? 2000.0 : 300.0);
  }
  if (opt_.damping.size() == 0) {
    opt_.damping.resize(d);
    for (int k = 0; k < d; ++k) opt_.damping[k] = isRotation(motion_, k) ? 0.1 : 10.0;
  }
  if (opt_.target.size() == 0) opt_.target = model.home();
  if (opt_.push.size() == 0) opt_.push = Wrench::Zero(d);
  hold_pose_ = model.home();
  e_.setZero(d);
}

void Hand::wrench(double t, const Pose& x, const Twist& xi, Wrench& w) noexcept {
  const int d = dof(motion_);
  w.setZero(d);
  if (opt_.type == HandOptions::Type::None || !(t >= opt_.start_time && t < opt_.end_time) ||
      x.size() != d || xi.size() != d)
    return;
  if (opt_.type == HandOptions::Type::Push) {
    // Half-sine pulse; its impulse is 2 push (end - start) / pi.
    const double T = opt_.end_time - opt_.start_time;
    w = opt_.push * std::sin(std::numbers::pi * (t - opt_.start_time) / T);
    return;
  }
  if (opt_.type == HandOptions::Type::Hold && !held_) {
    hold_pose_ = x;
    held_ = true;
  }
  const Pose& target = opt_.type == HandOptions::Type::Hold ? hold_pose_ : opt_.target;
  poseError(motion_, target, x, e_);
  // Spring-damper: w = K e - D xi (diagonal K, D in twist coordinates).
  w = opt_.stiffness.cwiseProduct(e_) - opt_.damping.cwiseProduct(xi);
}

}  // namespace cablekit
