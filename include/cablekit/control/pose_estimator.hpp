// The pose from the encoders: motor angles -> rest lengths -> stretched lengths under the last
// tensions (elongation compensation, thesis 5.6.2, (5.21), (5.27), the whole length from the
// exit's reference to the attachment stretching, as in Simulator and JointPositionController) ->
// forward kinematics (LM, or the involute method of 5.6.1 on the stretched lengths). Real-time
// once built.
#pragma once

#include <string>

#include "cablekit/control/drives.hpp"
#include "cablekit/kinematics/forward.hpp"

namespace cablekit {

/// Which forward kinematics the estimator runs.
enum class PoseEstimatorMethod {
  LevenbergMarquardt,  ///< All cables, warm-started from the last pose (forward.hpp).
  Involute,            ///< Thesis 5.6.1: the first two cables reeled on fixed pulleys (2T only).
};

/// Options of PoseEstimator.
struct PoseEstimatorOptions {
  PoseEstimatorMethod method = PoseEstimatorMethod::LevenbergMarquardt;
  bool elongation_compensation = true;  ///< Stretch the rest lengths by the tensions (5.6.2).
  /// First-order lag (s) applied to the given tensions before they stretch the lengths: the
  /// cables' tensions follow the commanded ones through the drum-cable dynamics, and stretching
  /// by a command that has not arrived yet closes a positive loop of gain ~ k L / EA with a stiff
  /// force field (docs/control.md, "Elongation compensation in force control"); 0: as given.
  double tension_time_constant = 0.0;
  double period = 1e-3;  ///< Time between two estimates (s), for that lag.
  /// LevenbergMarquardt: warm-start from the last two estimates extrapolated to this sample
  /// (2 x_k - x_{k-1}) rather than from the last one: a moving end-effector then starts within
  /// its acceleration's change of the solution.
  bool extrapolate = false;

  /// For LevenbergMarquardt (cold_start is ignored). Default accept_residual 1 mm RMS: measured
  /// lengths of a redundant robot never agree exactly (elasticity laws, encoder counts).
  ForwardOptions forward = [] {
    ForwardOptions o;
    o.accept_residual = 1e-3;
    return o;
  }();
  InvoluteOptions involute;  ///< For Involute (tensions are set per call).
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Forward kinematics from motor angles; one per thread. The model and drives must outlive it.
class PoseEstimator {
 public:
  /// Throws cablekit::Error on invalid options or when Involute has no usable cable pair.
  PoseEstimator(const RobotModel& model, const DriveMap& drives,
                const PoseEstimatorOptions& options = {});
  /// Warm start for the next estimate (e.g. the home pose after calibration); the tension lag
  /// restarts from the next tensions given.
  void reset(const Pose& x) noexcept;
  /// Pose from motor angles q with cable tensions f (the commanded ones, thesis footnote 9, lagged
  /// by tension_time_constant; any size-0 vector means zero) and blocks s. On success x is the new
  /// pose and the warm start.
  ForwardStatus estimate(const CableVector& q, const CableVector& f, const BlockVector& s,
                         Pose& x) noexcept;
  /// Geometric cable lengths of the last estimate (m).
  const CableVector& lengths() const { return lengths_; }
  /// Result of the last forward kinematics.
  const ForwardResult& result() const { return result_; }

 private:
  const RobotModel& model_;
  const DriveMap& drives_;
  PoseEstimatorOptions opt_;
  ForwardWorkspace ws_;
  ForwardResult result_;
  CableVector lengths_;
  CableVector tension_;  ///< The lagged tensions (empty until the first call).
  Pose last_;
  Pose prev_, guess_;  // the estimate before last_ (extrapolation), the warm start
  int a_ = -1, b_ = -1;
};

}  // namespace cablekit
