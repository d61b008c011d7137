// Measures of a run or an experiment: tracking errors as Ennaiem Table 4 (mean absolute, RMS,
// standard deviation, for position and orientation), pose accuracy and repeatability by ISO 9283
// (AP, RP = l + 3 S_l about the barycentre), and the per-axis repeatability of CUBE^2 eq. (12).
// Definitions and the readings of the garbled formulas: docs/dynamics.md "Measures". Offline:
// errors are cablekit::Error.
#pragma once

#include <vector>

#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// Statistics of error vectors e_i (i = 1..n), Ennaiem Table 4 with eps(i) = X_t(i) - X_m(i).
struct ErrorStatistics {
  int count = 0;                  ///< n.
  double mean_absolute = 0.0;     ///< (1/n) sum |e_i|.
  double rms = 0.0;               ///< sqrt((1/n) sum |e_i|^2).
  double standard_deviation = 0;  ///< sqrt(sum |e_i - e_mean|^2 / (n - 1)), 0 for n = 1.
  double max_absolute = 0.0;      ///< max |e_i|.
};
/// ErrorStatistics of the rows of e (n x k, one error vector per row); n >= 1.
ErrorStatistics errorStatistics(const Eigen::MatrixXd& e);

/// Ennaiem Table 4 for one trajectory.
struct TrackingErrors {
  /// Position error p_t - p_m (m), translation coordinates of the pattern.
  ErrorStatistics position;
  /// Orientation error (rad): the angle difference (1R2T), the rotation vector of R_t R_m^T
  /// (3R3T, 2R3T); count 0 for point patterns.
  ErrorStatistics orientation;
};
/// Error of one measured pose against the desired one: position p_t - p_m (m, translation
/// coordinates) and orientation (rad: the angle difference for 1R2T, the rotation vector of
/// R_t R_m^T for 3R3T and 2R3T, empty for point patterns), as trackingErrors uses them.
struct PoseError {
  Eigen::VectorXd position, orientation;
};
PoseError poseError(MotionPattern m, const Pose& desired, const Pose& measured);
/// Tracking errors between desired (true) and measured poses, sample by sample (same length).
TrackingErrors trackingErrors(MotionPattern m, const std::vector<Pose>& desired,
                              const std::vector<Pose>& measured);

/// ISO 9283 pose accuracy and pose repeatability at one commanded pose from n attained poses.
struct Iso9283Result {
  int count = 0;  ///< n (>= 2).
  /// Barycentre (x, y, z mean) of the attained positions (m); z = 0 for planar patterns.
  Vec3 barycentre = Vec3::Zero();
  Vec3 accuracy_axes = Vec3::Zero();  ///< AP_x, AP_y, AP_z = barycentre - commanded (m).
  double accuracy = 0.0;              ///< AP_P = |barycentre - commanded| (m).
  double mean_distance = 0.0;         ///< l = (1/n) sum l_j, l_j = |p_j - barycentre| (m).
  double distance_deviation = 0.0;    ///< S_l = sqrt(sum (l_j - l)^2 / (n - 1)) (m).
  double repeatability = 0.0;         ///< RP_l = l + 3 S_l (m).
  /// Orientation angles of the pattern (1R2T: theta; 2R3T: alpha, beta; 3R3T: roll, pitch, yaw):
  /// AP_a = mean(a_j) - a_c and RP_a = 3 S_a, S_a = sqrt(sum (a_j - mean)^2 / (n - 1)) (rad),
  /// differences wrapped to (-pi, pi]. Empty for point patterns.
  Pose accuracy_angles, repeatability_angles;
};
/// ISO 9283 AP and RP of the attained poses for the commanded pose.
Iso9283Result iso9283(MotionPattern m, const Pose& commanded, const std::vector<Pose>& attained);

/// Per-axis repeatability of CUBE^2 eq. (12), read as the per-axis form of ISO 9283:
/// l_i = |x_i - X|, L = (1/n) sum l_i, S = sqrt(sum (l_i - L)^2 / (n - 1)), R = L + 3 S.
struct AxisRepeatability {
  int count = 0;
  Vec3 mean_deviation = Vec3::Zero();  ///< L_x, L_y, L_z (m).
  Vec3 deviation_sd = Vec3::Zero();    ///< S_x, S_y, S_z (m).
  Vec3 repeatability = Vec3::Zero();   ///< R_x, R_y, R_z (m).
};
/// CUBE^2 eq. (12) per axis for attained positions (translation coordinates of the poses, n >= 2).
AxisRepeatability axisRepeatability(MotionPattern m, const std::vector<Pose>& attained);

}  // namespace cablekit
