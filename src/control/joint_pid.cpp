// Joint-space position control: IK, elongation compensation, feed-forward and PID (joint_pid.hpp).
#include "cablekit/control/joint_pid.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cablekit/control/force_control.hpp"
#include "cablekit/dynamics/platform.hpp"
#include "cablekit/error.hpp"
#include "cablekit/kinematics/elongation.hpp"

namespace cablekit {

namespace {

bool nonNegative(double v) {
  return !std::isnan(v) && v >= 0;
}

}  // namespace

std::string PidGains::validate() const {
  std::ostringstream e;
  if (!(std::isfinite(kp) && kp >= 0)) e << "kp must be finite and >= 0; ";
  if (!(std::isfinite(ki) && ki >= 0)) e << "ki must be finite and >= 0; ";
  if (!(std::isfinite(kd) && kd >= 0)) e << "kd must be finite and >= 0; ";
  if (!(nonNegative(integral_limit))) e << "integral_limit must be >= 0 (N m, may be infinite); ";
  if (!(output_limit > 0)) e << "output_limit must be > 0 (N m, may be infinite); ";
  if (!(output_floor < output_limit))
    e << "output_floor must be below output_limit (N m, may be -infinite); ";
  if (!(std::isfinite(derivative_filter_time) && derivative_filter_time >= 0))
    e << "derivative_filter_time must be finite and >= 0 (s); ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

double Pid::update(double e, double e_rate, double ff, double dt, bool& saturated) noexcept {
  if (g_.derivative_filter_time > 0 && primed_) {
    rate_ += dt / (g_.derivative_filter_time + dt) * (e_rate - rate_);  // first-order filter
  } else {
    rate_ = e_rate;
  }
  primed_ = true;
  double integral = integral_ + e * dt;
  if (g_.ki > 0) {  // clamp the integral action (anti-windup)
    const double lim = g_.integral_limit / g_.ki;
    integral = std::clamp(integral, -lim, lim);
  }
  const double pd = ff + g_.kp * e + g_.kd * rate_;
  const double lo = std::max(-g_.output_limit, g_.output_floor), hi = g_.output_limit;
  double u = pd + g_.ki * integral;
  saturated = std::abs(u) > g_.output_limit;
  // Conditional integration: no further wind-up against a bound (u grows with e).
  if (g_.ki > 0 && ((u > hi && e > 0) || (u < lo && e < 0))) {
    integral = integral_;
    u = pd + g_.ki * integral;
  }
  integral_ = integral;
  at_floor_ = u < lo && lo == g_.output_floor;
  return std::clamp(u, lo, hi);
}

const char* toString(JointControlStatus s) {
  switch (s) {
    case JointControlStatus::Ok:
      return "ok";
    case JointControlStatus::Saturated:
      return "output saturated";
    case JointControlStatus::TensionFallback:
      return "no feasible feed-forward tensions";
    case JointControlStatus::KinematicsFailed:
      return "kinematics failed";
    case JointControlStatus::WrongSize:
      return "wrong size";
    case JointControlStatus::NonFinite:
      return "non-finite input";
  }
  return "unknown";
}

std::string JointControlOptions::validate(int n) const {
  std::ostringstream e;
  if (motor_gains.empty()) {
    if (const std::string g = gains.validate(); !g.empty()) e << "gains: " << g << "; ";
  } else if (static_cast<int>(motor_gains.size()) != n) {
    e << "motor_gains needs " << n << " entries (one per cable) or none; ";
  } else {
    for (size_t i = 0; i < motor_gains.size(); ++i)
      if (const std::string g = motor_gains[i].validate(); !g.empty())
        e << "motor_gains[" << i << "]: " << g << "; ";
  }
  if (!(reference_tension_fraction >= 0 && reference_tension_fraction <= 1))
    e << "reference_tension_fraction must be in [0, 1]; ";
  if (const std::string t = tension.validate(); !t.empty()) e << "tension: " << t << "; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

JointPositionController::JointPositionController(const RobotModel& model, const DriveMap& drives,
                                                 const JointControlOptions& options)
    : model_(model), drives_(drives), opt_(options), kin_(model) {
  const int n = model.numCables();
  if (const std::string e = opt_.validate(n); !e.empty())
    throw Error("JointPositionController options for robot '" + model.name() + "': " + e);
  if (drives.size() != n)
    throw Error("JointPositionController: the drive map does not belong to robot '" + model.name() +
                "'");
  for (int i = 0; i < n; ++i)
    pid_.emplace_back(opt_.motor_gains.empty() ? opt_.gains
                                               : opt_.motor_gains[static_cast<size_t>(i)]);
  f_min_.resize(n), f_max_.resize(n);
  for (int i = 0; i < n; ++i) f_min_[i] = model.cable(i).f_min, f_max_[i] = model.cable(i).f_max;
  f_ref_ = f_min_ + opt_.reference_tension_fraction * (f_max_ - f_min_);
  last_q_ref_.setZero(n);
  td_.f.setZero(n);
}

void JointPositionController::reset() noexcept {
  for (Pid& p : pid_) p.reset();
  have_ref_ = false;
}

JointControlStatus JointPositionController::setPoints(const TrajectoryState& ref,
                                                      const BlockVector& s, double tilt,
                                                      JointCommand& out) noexcept {
  const int n = model_.numCables(), d = model_.dof();
  if (ref.pose.size() != d || ref.velocity.size() != d || ref.acceleration.size() != d ||
      s.size() != model_.numBlocks())
    return JointControlStatus::WrongSize;
  if (!ref.pose.allFinite() || !ref.velocity.allFinite() || !ref.acceleration.allFinite() ||
      !s.allFinite() || !std::isfinite(tilt))
    return JointControlStatus::NonFinite;
  out.q_ref.resize(n), out.qd_ref.resize(n), out.f_ff.resize(n), out.torque_ff.resize(n);
  out.length.resize(n);
  if (inverseKinematics(model_, ref.pose, s, kin_, kAll) != KinematicsStatus::Ok) {
    out.q_ref = have_ref_ ? last_q_ref_ : CableVector::Zero(n);
    out.qd_ref.setZero(), out.f_ff.setZero(), out.torque_ff.setZero(), out.length.setZero();
    return JointControlStatus::KinematicsFailed;
  }
  JointControlStatus status = JointControlStatus::Ok;
  // Feed-forward wrench and tensions.
  if (opt_.feed_forward == FeedForward::None) {
    out.f_ff.setZero();
  } else {
    Wrench w(d);
    bool ok = true;
    if (opt_.feed_forward == FeedForward::Static) {
      gravityCompensation(model_, ref.pose, tilt, w);  // (5.46)
    } else {
      Twist xi, a;
      ok = twistFromPoseRate(model_.motion(), ref.pose, ref.velocity, xi) == DynamicsStatus::Ok &&
           twistRateFromPoseAcceleration(model_.motion(), ref.pose, ref.velocity, ref.acceleration,
                                         a) == DynamicsStatus::Ok &&
           inverseDynamics(model_, kin_, xi, a, tiltedGravity(model_, tilt), Wrench::Zero(d),
                           w) == DynamicsStatus::Ok;  // Ennaiem (5)
    }
    if (ok) {
      nearestTensions(kin_.A, w, f_min_, f_max_, f_ref_, opt_.tension, td_);
      // A rank-deficient A (CUBE^2 near home) has dependent rows the exact solver cannot take:
      // the wrench the cables can exert, on A's well-conditioned row space.
      double dropped = 0.0;
      if (!td_.ok())
        rowSpaceNearestTensions(kin_.A, w, f_min_, f_max_, f_ref_, opt_.tension, 1e-6, td_,
                                dropped);
    }
    if (ok && td_.ok()) {
      out.f_ff = td_.f;
    } else {
      out.f_ff = f_ref_;
      status = JointControlStatus::TensionFallback;
    }
  }
  // Set-points: rest lengths that give f_ff at the reference lengths (5.21), (5.28); rates from
  // l' = J x' (the slow change of the stretch is neglected).
  CableVector ldot(n);
  ldot.noalias() = kin_.J * ref.velocity;
  for (int i = 0; i < n; ++i) {
    const Cable& c = model_.cable(i);
    out.length[i] = kin_.length[i];
    const double l0 = opt_.elongation_compensation
                          ? cableRestLength(c, kin_.length[i], out.f_ff[i])
                          : kin_.length[i] - (c.spring ? c.spring->free_length : 0.0);
    out.q_ref[i] = drives_.motorAngle(i, l0);
    out.qd_ref[i] = drives_.motorSpeed(i, ldot[i]);
    out.torque_ff[i] = drives_.torque(i, out.f_ff[i]);
  }
  last_q_ref_ = out.q_ref;
  have_ref_ = true;
  return status;
}

JointControlStatus JointPositionController::cycle(const TrajectoryState& ref, const BlockVector& s,
                                                  double tilt, const CableVector& q,
                                                  const CableVector& qd, double dt,
                                                  JointCommand& out) noexcept {
  const int n = model_.numCables();
  out.torque.setZero(n);
  if (q.size() != n || qd.size() != n) return JointControlStatus::WrongSize;
  if (!q.allFinite() || !qd.allFinite() || !std::isfinite(dt) || dt <= 0)
    return JointControlStatus::NonFinite;
  JointControlStatus status = setPoints(ref, s, tilt, out);
  if (status == JointControlStatus::WrongSize || status == JointControlStatus::NonFinite)
    return status;
  bool anySaturated = false;
  out.at_floor = 0;
  for (int i = 0; i < n; ++i) {
    bool sat = false;
    Pid& pid = pid_[static_cast<size_t>(i)];
    out.torque[i] =
        pid.update(q[i] - out.q_ref[i], qd[i] - out.qd_ref[i], out.torque_ff[i], dt, sat);
    anySaturated = anySaturated || sat;
    out.at_floor += pid.atFloor() ? 1 : 0;
  }
  if (status == JointControlStatus::Ok && anySaturated) status = JointControlStatus::Saturated;
  return status;
}

}  // namespace cablekit
