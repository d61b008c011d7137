// Forward kinematics from motor angles with elongation compensation (pose_estimator.hpp).
#include "cablekit/control/pose_estimator.hpp"

#include <cmath>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/elongation.hpp"

namespace cablekit {

std::string PoseEstimatorOptions::validate() const {
  if (const std::string e = forward.validate(); !e.empty()) return "forward: " + e;
  if (involute.max_iterations < 1) return "involute.max_iterations must be >= 1";
  if (!(involute.tolerance > 0)) return "involute.tolerance must be > 0";
  if (!(tension_time_constant >= 0 && std::isfinite(tension_time_constant)))
    return "tension_time_constant must be >= 0 (s)";
  if (!(period > 0 && std::isfinite(period))) return "period must be > 0 (s)";
  return {};
}

PoseEstimator::PoseEstimator(const RobotModel& model, const DriveMap& drives,
                             const PoseEstimatorOptions& options)
    : model_(model), drives_(drives), opt_(options), ws_(model) {
  if (const std::string e = opt_.validate(); !e.empty())
    throw Error("PoseEstimator options for robot '" + model.name() + "': " + e);
  if (drives.size() != model.numCables())
    throw Error("PoseEstimator: the drive map does not belong to robot '" + model.name() + "'");
  opt_.forward.cold_start = false;
  if (opt_.method == PoseEstimatorMethod::Involute) {
    const auto [a, b] = involuteCablePair(model);
    if (a < 0)
      throw Error(
          "PoseEstimator: the involute method (thesis 5.6.1) needs a planar point robot "
          "with two cables reeled on fixed pulleys; robot '" +
          model.name() + "' has none: use PoseEstimatorMethod::LevenbergMarquardt");
    a_ = a, b_ = b;
  }
  lengths_.setZero(model.numCables());
  tension_.resize(0);
  last_ = model.home();
  result_.pose = last_;
}

void PoseEstimator::reset(const Pose& x) noexcept {
  if (x.size() == model_.dof() && x.allFinite()) last_ = x;
  prev_.resize(0);
  tension_.resize(0);
}

ForwardStatus PoseEstimator::estimate(const CableVector& q, const CableVector& f,
                                      const BlockVector& s, Pose& x) noexcept {
  const int n = model_.numCables();
  if (q.size() != n || (f.size() != 0 && f.size() != n) || !q.allFinite() ||
      (f.size() == n && !f.allFinite())) {
    result_.status = ForwardStatus::InvalidInput;
    x = last_;
    return result_.status;
  }
  const bool stretch = opt_.elongation_compensation && f.size() == n;
  if (stretch) {
    // The lag: exact discretisation of tau df/dt = f_cmd - f over one period.
    if (tension_.size() != n || opt_.tension_time_constant == 0)
      tension_ = f;
    else
      tension_ += (1.0 - std::exp(-opt_.period / opt_.tension_time_constant)) * (f - tension_);
  }
  for (int i = 0; i < n; ++i) {
    const double l0 = drives_.restLength(i, q[i]);
    const double fi = stretch ? tension_[i] : 0.0;
    lengths_[i] = totalLength(model_.cable(i), l0, fi);  // (5.21), (5.27)
  }
  if (opt_.method == PoseEstimatorMethod::Involute) {
    // One convention with the simulator and the joint controller (docs/kinematics.md, "Which part
    // of a cable stretches"): the whole length from the exit's reference over the wrap to the
    // attachment stretches, so the involute gets the stretched lengths and no tension, not the
    // free-span-only stretch of (5.22).
    InvoluteOptions io = opt_.involute;
    io.tension_a = 0.0;
    io.tension_b = 0.0;
    involuteForwardKinematics(model_, lengths_, a_, b_, io, result_);
  } else {
    guess_ = last_;
    if (opt_.extrapolate && prev_.size() == last_.size()) guess_ += last_ - prev_;
    forwardKinematics(model_, lengths_, s, guess_, opt_.forward, ws_, result_);
  }
  const ForwardStatus st = result_.status;
  if (st == ForwardStatus::Converged || st == ForwardStatus::Singular) {
    prev_ = last_;
    last_ = result_.pose;
  }
  x = last_;
  return st;
}

}  // namespace cablekit
