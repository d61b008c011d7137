// Checks of an exercise on a robot: workspace box, inverse kinematics and the static tensions
// that balance the platform's weight along the trajectory (docs/exercises.md).
#pragma once

#include <string>

#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/trajectory/trajectory.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// Options of checkExercise.
struct ExerciseCheckOptions {
  double rate_hz = 100.0;   ///< Check at this rate, and at every knot.
  bool tensions = true;     ///< Also quasi-static tension feasibility (gravity only).
  double tolerance = 1e-9;  ///< Slack on the workspace box (m, rad).
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};
/// Result of checkExercise: counts of failing samples and the first failure of each kind.
struct ExerciseCheck {
  int samples = 0;
  int outside_workspace = 0;  ///< Samples outside the model's workspace box.
  double first_outside_time = 0;
  std::string first_outside_coordinate;
  int ik_failures = 0;  ///< Samples where inverse kinematics failed.
  double first_ik_failure_time = 0;
  KinematicsStatus first_ik_status = KinematicsStatus::Ok;
  int tension_failures = 0;  ///< Samples with no tensions within [f_min, f_max] (static).
  double first_tension_failure_time = 0;
  CableVector min_length, max_length;    ///< Cable lengths over the samples (m).
  CableVector min_tension, max_tension;  ///< Minimum-norm static tensions (N), when checked.
  /// No failure of any kind.
  bool ok() const { return outside_workspace == 0 && ik_failures == 0 && tension_failures == 0; }
  /// Empty when ok(), otherwise the first failure in words: "leaves the workspace box at t =
  /// 1.250 s (x)", "has no inverse kinematics at t = ...", "needs tensions outside [f_min, f_max]
  /// at t = ...".
  std::string failure() const;
};
/// Checks the trajectory against the robot: motion pattern (throws when it differs), workspace
/// box, inverse kinematics (blocks at home), and tensions balancing gravity (thesis (5.46)).
ExerciseCheck checkExercise(const RobotModel& model, const Trajectory& trajectory,
                            const ExerciseCheckOptions& options = {});

}  // namespace cablekit
