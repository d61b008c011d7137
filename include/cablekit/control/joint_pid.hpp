// Joint-space position control (CUBE² Fig. 15b, Ennaiem Fig. 12): inverse kinematics of the
// reference to motor angles, with the elongation compensation of thesis 5.6.2 (rest lengths that
// give the feed-forward tensions, (5.21), (5.28)), then feed-forward plus PID per motor with
// anti-windup and output limits. Torque output; the angle set-points serve position-mode drives.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "cablekit/control/drives.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/statics/tension_distribution.hpp"
#include "cablekit/trajectory/trajectory.hpp"

namespace cablekit {

/// Gains and limits of one motor's PID, acting on e = q - q_ref (rad; positive when too much
/// cable is paid out, so a positive torque winds it in).
struct PidGains {
  double kp = 0.0;  ///< N m / rad.
  double ki = 0.0;  ///< N m / (rad s).
  double kd = 0.0;  ///< N m s / rad.
  /// Largest |ki * integral| (N m): the integrator is clamped there (anti-windup).
  double integral_limit = std::numeric_limits<double>::infinity();
  /// Largest |torque| after feed-forward (N m); the integrator stops when the output saturates
  /// in the direction of the error (conditional integration).
  double output_limit = std::numeric_limits<double>::infinity();
  /// Lowest output (N m): the tension floor, the torque of f_min that keeps a cable taut when the
  /// PID would pay it out slack; the integrator stops there as at the limit. -inf: none.
  double output_floor = -std::numeric_limits<double>::infinity();
  /// Time constant of the first-order filter on the error rate (s); 0: unfiltered.
  double derivative_filter_time = 0.0;
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// One motor's PID state with anti-windup (real-time, allocation-free).
class Pid {
 public:
  Pid() = default;
  /// Gains must be valid (PidGains::validate).
  explicit Pid(const PidGains& gains) : g_(gains) {}
  /// Clears integrator and filter.
  void reset() noexcept { integral_ = 0.0, rate_ = 0.0, primed_ = false; }
  /// Output u = ff + kp e + ki int(e) + kd e' limited to [max(-output_limit, output_floor),
  /// output_limit]; `saturated` tells if +-output_limit was hit, atFloor() if the floor was. e' is
  /// the measured error rate (filtered when derivative_filter_time > 0).
  double update(double e, double e_rate, double ff, double dt, bool& saturated) noexcept;
  /// The last update was raised to output_floor.
  bool atFloor() const noexcept { return at_floor_; }
  /// Integrator value int(e) dt (rad s).
  double integral() const noexcept { return integral_; }
  const PidGains& gains() const noexcept { return g_; }

 private:
  PidGains g_;
  double integral_ = 0.0, rate_ = 0.0;
  bool primed_ = false, at_floor_ = false;
};

/// What the joint controller feeds forward.
enum class FeedForward {
  None,     ///< PID only (CUBE² Fig. 15b).
  Static,   ///< Tensions balancing gravity at the reference pose (5.46).
  Dynamic,  ///< Tensions of the inverse dynamics of the reference (Ennaiem (5); Fig. 12).
};

/// Options of JointPositionController.
struct JointControlOptions {
  PidGains gains;                     ///< For every motor...
  std::vector<PidGains> motor_gains;  ///< ... unless given per motor (size = cables).
  FeedForward feed_forward = FeedForward::Dynamic;
  bool elongation_compensation = true;  ///< Set-points from the rest lengths under tension (5.6.2).
  /// Feed-forward tensions: min |f - f_ref| with A f = w, f_min <= f <= f_max, and
  /// f_ref = f_min + this (f_max - f_min): the internal force that keeps the cables taut.
  double reference_tension_fraction = 0.1;
  TensionOptions tension;  ///< Of the tension distribution.
  /// Empty when valid for n cables, otherwise what is wrong.
  std::string validate(int n) const;
};

/// Outcome of one joint-control cycle.
enum class JointControlStatus {
  Ok,                ///< Torques computed.
  Saturated,         ///< Some motor hit its output limit.
  TensionFallback,   ///< No feasible feed-forward tensions: f_ref used, PID still active.
  KinematicsFailed,  ///< IK of the reference failed: set-points held, PID on the last ones.
  WrongSize,         ///< An input has the wrong size: zero torques.
  NonFinite,         ///< Non-finite input: zero torques.
};
/// Readable name of a status.
const char* toString(JointControlStatus s);

/// Output of one cycle.
struct JointCommand {
  CableVector q_ref;      ///< Motor angle set-points (rad) (the command of position-mode drives).
  CableVector qd_ref;     ///< Motor speed set-points (rad/s).
  CableVector f_ff;       ///< Feed-forward tensions (N).
  CableVector torque_ff;  ///< r f_ff / G (N m).
  CableVector torque;     ///< Commanded torques (N m), positive winds in.
  CableVector length;     ///< Geometric cable lengths of the reference (m).
  int at_floor = 0;       ///< Motors raised to their tension floor in the last cycle.
};

/// Joint-space position controller; one per thread. The model and drives must outlive it.
class JointPositionController {
 public:
  /// Throws cablekit::Error on invalid options.
  JointPositionController(const RobotModel& model, const DriveMap& drives,
                          const JointControlOptions& options = {});
  /// Clears the PID states (after a stop or before a new exercise).
  void reset() noexcept;
  /// One cycle of period dt: reference state (pose, pose rates, accelerations), blocks s, table
  /// tilt (rad), measured motor angles q and speeds qd. Real-time.
  JointControlStatus cycle(const TrajectoryState& reference, const BlockVector& s, double tilt,
                           const CableVector& q, const CableVector& qd, double dt,
                           JointCommand& out) noexcept;
  /// Set-points only (IK, feed-forward, elongation compensation) for a reference.
  JointControlStatus setPoints(const TrajectoryState& reference, const BlockVector& s, double tilt,
                               JointCommand& out) noexcept;
  const JointControlOptions& options() const { return opt_; }

 private:
  const RobotModel& model_;
  const DriveMap& drives_;
  JointControlOptions opt_;
  std::vector<Pid> pid_;
  KinematicsData kin_;
  MinimumNormResult td_;
  CableVector f_min_, f_max_, f_ref_, last_q_ref_;
  bool have_ref_ = false;
};

}  // namespace cablekit
