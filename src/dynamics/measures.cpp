// Tracking errors (Ennaiem Table 4), ISO 9283 AP/RP and CUBE^2 eq. (12) (docs/dynamics.md,
// "Measures").
#include "cablekit/dynamics/measures.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "cablekit/error.hpp"
#include "cablekit/kinematics/inverse.hpp"

namespace cablekit {

namespace {

void checkPoses(MotionPattern m, const std::vector<Pose>& poses, const char* what,
                size_t min_count) {
  if (poses.size() < min_count)
    throw Error(std::string(what) + ": needs at least " + std::to_string(min_count) +
                " poses, got " + std::to_string(poses.size()));
  for (size_t j = 0; j < poses.size(); ++j) {
    if (poses[j].size() != dof(m))
      throw Error(std::string(what) + ": pose " + std::to_string(j + 1) + " has " +
                  std::to_string(poses[j].size()) + " coordinates, " + shortName(m) + " needs " +
                  std::to_string(dof(m)));
    if (!poses[j].allFinite())
      throw Error(std::string(what) + ": pose " + std::to_string(j + 1) + " is not finite");
  }
}

Vec3 position(MotionPattern m, const Pose& x) {
  Vec3 p = Vec3::Zero();
  p.head(translationDof(m)) = x.head(translationDof(m));
  return p;
}

}  // namespace

ErrorStatistics errorStatistics(const Eigen::MatrixXd& e) {
  const Eigen::Index n = e.rows();
  if (n < 1) throw Error("errorStatistics: needs at least one error vector");
  if (!e.allFinite()) throw Error("errorStatistics: errors must be finite");
  ErrorStatistics s;
  s.count = static_cast<int>(n);
  if (e.cols() == 0) return s;
  const Eigen::VectorXd norms = e.rowwise().norm();
  s.mean_absolute = norms.mean();                      // Ennaiem Table 4, mean absolute error
  s.rms = std::sqrt(norms.squaredNorm() / double(n));  // Table 4, root-mean-square error
  s.max_absolute = norms.maxCoeff();
  if (n > 1) {
    const Eigen::RowVectorXd mean = e.colwise().mean();
    // Table 4, error standard deviation of eps(i) about its mean (vector form).
    s.standard_deviation = std::sqrt((e.rowwise() - mean).squaredNorm() / double(n - 1));
  }
  return s;
}

PoseError poseError(MotionPattern m, const Pose& xt, const Pose& xm) {
  const int t = translationDof(m), r = dof(m) - t;
  const int rot = m == MotionPattern::SpatialAxis ? 3 : r;  // 2R3T: the full rotation vector
  PoseError e;
  e.position = xt.head(t) - xm.head(t);
  e.orientation.resize(rot);
  if (m == MotionPattern::PlanarRigid) {
    e.orientation[0] = std::remainder(xt[2] - xm[2], 2 * std::numbers::pi);
  } else if (rot > 0) {
    const Eigen::AngleAxisd aa(rotationMatrix(m, xt) * rotationMatrix(m, xm).transpose());
    e.orientation = aa.angle() * aa.axis();
  }
  return e;
}

TrackingErrors trackingErrors(MotionPattern m, const std::vector<Pose>& desired,
                              const std::vector<Pose>& measured) {
  checkPoses(m, desired, "trackingErrors (desired)", 1);
  checkPoses(m, measured, "trackingErrors (measured)", 1);
  if (desired.size() != measured.size())
    throw Error("trackingErrors: " + std::to_string(desired.size()) + " desired but " +
                std::to_string(measured.size()) + " measured poses; give one measured per desired");
  const int n = static_cast<int>(desired.size()), t = translationDof(m), r = dof(m) - t;
  const int rot = m == MotionPattern::SpatialAxis ? 3 : r;
  Eigen::MatrixXd ep(n, t), eo(n, rot);
  for (int j = 0; j < n; ++j) {
    const PoseError e =
        poseError(m, desired[static_cast<size_t>(j)], measured[static_cast<size_t>(j)]);
    ep.row(j) = e.position.transpose();
    if (rot > 0) eo.row(j) = e.orientation.transpose();
  }
  TrackingErrors out;
  out.position = errorStatistics(ep);
  if (rot > 0) out.orientation = errorStatistics(eo);
  return out;
}

Iso9283Result iso9283(MotionPattern m, const Pose& commanded, const std::vector<Pose>& attained) {
  checkPoses(m, attained, "iso9283 (attained)", 2);
  checkPoses(m, {commanded}, "iso9283 (commanded)", 1);
  const int n = static_cast<int>(attained.size()), t = translationDof(m), r = dof(m) - t;
  Iso9283Result out;
  out.count = n;
  for (const Pose& x : attained) out.barycentre += position(m, x) / n;
  out.accuracy_axes = out.barycentre - position(m, commanded);  // ISO 9283 AP_x, AP_y, AP_z
  out.accuracy = out.accuracy_axes.norm();                      // ISO 9283 AP_P
  Eigen::VectorXd l(n);
  for (int j = 0; j < n; ++j)
    l[j] = (position(m, attained[static_cast<size_t>(j)]) - out.barycentre).norm();
  out.mean_distance = l.mean();
  out.distance_deviation = std::sqrt((l.array() - out.mean_distance).square().sum() / (n - 1));
  out.repeatability = out.mean_distance + 3 * out.distance_deviation;  // ISO 9283 RP_l
  out.accuracy_angles.setZero(r), out.repeatability_angles.setZero(r);
  for (int k = 0; k < r; ++k) {
    // Angles relative to the commanded one, wrapped, so that means do not jump at +-pi.
    Eigen::VectorXd a(n);
    for (int j = 0; j < n; ++j)
      a[j] = std::remainder(attained[static_cast<size_t>(j)][t + k] - commanded[t + k],
                            2 * std::numbers::pi);
    const double mean = a.mean();
    out.accuracy_angles[k] = mean;  // ISO 9283 AP_a = mean(a_j) - a_c
    out.repeatability_angles[k] =
        3 * std::sqrt((a.array() - mean).square().sum() / (n - 1));  // ISO 9283 RP_a = 3 S_a
  }
  return out;
}

AxisRepeatability axisRepeatability(MotionPattern m, const std::vector<Pose>& attained) {
  checkPoses(m, attained, "axisRepeatability", 2);
  const int n = static_cast<int>(attained.size());
  AxisRepeatability out;
  out.count = n;
  Vec3 mean = Vec3::Zero();
  for (const Pose& x : attained) mean += position(m, x) / n;
  Eigen::MatrixXd l(n, 3);
  for (int j = 0; j < n; ++j)
    l.row(j) = (position(m, attained[static_cast<size_t>(j)]) - mean).cwiseAbs().transpose();
  // CUBE^2 (12): l_i = |x_i - X|, L = mean l_i, S = sd of l_i, R = L + 3 S (per axis).
  out.mean_deviation = l.colwise().mean().transpose();
  for (int k = 0; k < 3; ++k)
    out.deviation_sd[k] =
        std::sqrt((l.col(k).array() - out.mean_deviation[k]).square().sum() / (n - 1));
  out.repeatability = out.mean_deviation + 3 * out.deviation_sd;
  return out;
}

}  // namespace cablekit
