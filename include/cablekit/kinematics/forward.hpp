// Forward kinematics: Levenberg-Marquardt on the analytic length Jacobian, and the involute
// method of the thesis (5.4)-(5.19), (5.22) for cables reeled directly on pulleys.
#pragma once

#include <string>
#include <utility>

#include "cablekit/kinematics/inverse.hpp"

namespace cablekit {

/// Termination of a forward kinematics solve.
enum class ForwardStatus {
  Converged,  ///< Residual at or below tolerance (consistent lengths) or stationary least squares.
  Singular,   ///< Converged, but the length Jacobian is (near) rank deficient there.
  MaxIterations,  ///< Iteration limit reached before convergence.
  Failed,         ///< No acceptable pose found (e.g. lengths no pose can produce).
  InvalidInput,   ///< Wrong sizes or non-finite lengths; pose left at the start value.
};
/// Readable name of a status.
const char* toString(ForwardStatus s);

/// Options of forwardKinematics (defaults documented in docs/kinematics.md).
struct ForwardOptions {
  int max_iterations = 60;            ///< LM iterations per start.
  double residual_tolerance = 1e-13;  ///< Stop when the RMS length residual (m) is below this.
  double step_tolerance = 1e-15;      ///< Stop when the step norm falls below this (relative).
  /// Weight w of a prior at the warm start: minimises |l(x) - l|^2 + w^2 |x - x_start|^2, so a
  /// direction the lengths barely see (singular value below ~w, CUBE^2's yaw at home) stays where
  /// it was instead of drifting for iterations; m of cable per pose unit; 0: none.
  double prior_weight = 0.0;
  double initial_damping = 1e-6;  ///< Initial LM damping relative to diag(J^T J).
  double singular_ratio = 1e-6;   ///< sigma_min / sigma_max below which the result is Singular.
  /// Estimate ForwardResult::condition (a Cholesky factor and its condition estimate); false:
  /// left NaN and the result never Singular (a real-time loop that accepts both).
  bool estimate_condition = true;
  double accept_residual = 1e-7;  ///< RMS residual (m) above which a start is deemed failed.
  bool cold_start = false;        ///< Ignore the initial pose; try the home pose and a seed grid.
  /// Returns an empty string when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Result of a forward kinematics solve.
struct ForwardResult {
  ForwardStatus status = ForwardStatus::Failed;
  Pose pose;               ///< Solution (always finite).
  double residual = 0.0;   ///< RMS length residual at the solution (m).
  int iterations = 0;      ///< Total LM iterations over all starts.
  int starts = 0;          ///< Starting points tried.
  double condition = 0.0;  ///< sigma_min / sigma_max of the length Jacobian at the solution.
};

/// Preallocated scratch for forwardKinematics; one per thread.
struct ForwardWorkspace {
  explicit ForwardWorkspace(const RobotModel& model);
  KinematicsData kin;
  KinematicsData trial;
};

/// Pose whose cable lengths match `lengths` with the blocks at `blocks`, starting from `start`
/// (warm start) or from seeds (options.cold_start). Allocation-free, never throws.
void forwardKinematics(const RobotModel& model, const CableVector& lengths,
                       const BlockVector& blocks, const Pose& start, const ForwardOptions& options,
                       ForwardWorkspace& ws, ForwardResult& result) noexcept;
/// Same with the blocks at home.
void forwardKinematics(const RobotModel& model, const CableVector& lengths, const Pose& start,
                       const ForwardOptions& options, ForwardWorkspace& ws,
                       ForwardResult& result) noexcept;

/// Options of the involute method (thesis 5.6.1).
struct InvoluteOptions {
  int max_iterations = 50;         ///< Newton iterations.
  int steepest_descent_steps = 3;  ///< First iterations by steepest descent (thesis 5.6.1).
  double tolerance = 1e-14;        ///< Stop when |P1 - P2| / radius falls below this.
  double tension_a = 0.0;          ///< Tension of cable a (N) for the elongation of (5.22).
  double tension_b = 0.0;          ///< Tension of cable b (N).
};

/// The first two cables usable by involuteForwardKinematics (reeled on fixed pulleys, attached at
/// the platform point of a planar point robot), or {-1, -1}.
std::pair<int, int> involuteCablePair(const RobotModel& model) noexcept;

/// Planar point robots whose cables a and b are reeled on fixed pulleys: position from the two
/// unstretched cable lengths (motor angles) by Newton minimisation of |P_a - P_b|^2 (5.10)-(5.18).
void involuteForwardKinematics(const RobotModel& model, const CableVector& lengths, int cable_a,
                               int cable_b, const InvoluteOptions& options,
                               ForwardResult& result) noexcept;

}  // namespace cablekit
