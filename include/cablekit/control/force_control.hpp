// Force control in torque mode (Sophia-3, thesis 5.6.4-5.6.5): the operational force becomes cable
// tensions by the exact minimum-norm distribution (5.43), is kept within f_max by saturation
// scaling (5.6.5), and becomes motor torques; gravity on the tilted table is compensated (5.46).
#pragma once

#include <string>

#include "cablekit/control/drives.hpp"
#include "cablekit/kinematics/inverse.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/statics/tension_distribution.hpp"

namespace cablekit {

/// What happens when a tension of the distribution exceeds f_max.
enum class SaturationMode {
  None,   ///< Command the tensions as computed (they may exceed f_max).
  Clamp,  ///< Each tension clipped to [f_min, f_max]: what torque-limited drives do by themselves,
          ///< the uncontrolled saturation F_sat of thesis 5.7 (force changes direction).
  Scale,  ///< Thesis 5.6.5: f' = s f with the most stressed cable at f_max (f' may drop below
          ///< f_min); the exerted force keeps its direction, including the gravity part.
  ScaleAboutBase,  ///< f' = f_b + s (f - f_b) with f_b the tensions of gravity compensation alone:
                   ///< only the field force is scaled (its direction kept), gravity stays fully
                   ///< compensated and f' >= f_min. Default.
};
/// Readable name of a mode.
const char* toString(SaturationMode m);

/// Options of ForceController.
struct ForceControlOptions {
  SaturationMode saturation = SaturationMode::ScaleAboutBase;
  bool gravity_compensation = true;  ///< Add the cable wrench that holds the weight (5.46).
  CableVector f_min;                 ///< Lowest tension per cable (N); empty: the robot's.
  CableVector f_max;       ///< Highest tension per cable (N); empty: the robot's (5.7 used 100 N).
  TensionOptions tension;  ///< Of minimumNormTensions.
  /// Empty when valid for a robot with n cables, otherwise what is wrong.
  std::string validate(int n) const;
};

/// Outcome of one force-control cycle.
enum class ForceControlStatus {
  Ok,          ///< Tensions within bounds, exerted wrench = requested.
  Scaled,      ///< Saturation scaling reduced the field force (direction kept).
  Clamped,     ///< Tensions clipped (SaturationMode::Clamp, or the base itself saturates).
  Exceeded,    ///< SaturationMode::None and some tension above f_max (commanded anyway).
  Infeasible,  ///< No tensions >= f_min give the wrench (outside the wrench-feasible set): the
               ///< command is the gravity-compensation tensions, else f_min on every cable.
  KinematicsFailed,  ///< inverseKinematics failed: torques are those of f_min.
  WrongSize,         ///< Pose, block or wrench of the wrong size: outputs zero.
  NonFinite,         ///< Non-finite input: torques of f_min.
};
/// Readable name of a status.
const char* toString(ForceControlStatus s);

/// Output of one force-control cycle.
struct ForceCommand {
  Wrench requested;         ///< Cable wrench requested: F + gravity compensation (thesis (5.39)).
  Wrench exerted;           ///< A f with the commanded tensions.
  CableVector f_ideal;      ///< Minimum-norm tensions with f >= f_min only ((5.44), no f_max).
  CableVector f;            ///< Commanded tensions (N).
  CableVector torque;       ///< Motor torques r f / G (N m), positive winds in.
  CableVector motor_angle;  ///< Position-mode set-point: the rest length giving f at the current
                            ///< length, (5.28), as motor angle (thesis: the lower motor).
  double scale = 1.0;       ///< Saturation scale s (1 when not scaled).
};

/// Cable wrench that holds the platform's weight on a table tilted by `tilt` (rad):
/// -gravityWrench with tiltedGravity, thesis (5.46) F_par = m g sin(tilt) for a point mass.
void gravityCompensation(const RobotModel& model, const Pose& x, double tilt, Wrench& w) noexcept;

/// Tensions holding pose x at rest with blocks s (empty: home) against gravityCompensation at
/// `tilt`: the minimum-norm solution within [f_lo, f_max] (tension_distribution.hpp). False,
/// f = f_lo, where the inverse kinematics fails or no tensions within the bounds hold x. Offline
/// (allocates).
bool restTensions(const RobotModel& model, const Pose& x, double tilt, const CableVector& f_lo,
                  const CableVector& f_max, CableVector& f, const BlockVector& s = {});

/// Wrench of a planar force (N) in the robot's wrench coordinates (zero moment for 1R2T).
Wrench planarForceWrench(MotionPattern m, const Vec2& force) noexcept;

/// Torque-mode force controller (thesis 5.6.5); one per thread, holds its scratch. The model and
/// the drive map must outlive it.
class ForceController {
 public:
  /// Throws cablekit::Error on invalid options.
  ForceController(const RobotModel& model, const DriveMap& drives,
                  const ForceControlOptions& options = {});

  /// One cycle at pose x with blocks s: wrench F exerted on the hand by the field (pattern
  /// coordinates), table tilt (rad, the potentiometer). Real-time.
  ForceControlStatus cycle(const Pose& x, const BlockVector& s, const Wrench& F, double tilt,
                           ForceCommand& out) noexcept;
  /// Same with kinematics already computed at x (kStructure at least).
  ForceControlStatus cycle(const KinematicsData& kin, const Pose& x, const Wrench& F, double tilt,
                           ForceCommand& out) noexcept;
  /// Bounds in use.
  const CableVector& fMin() const { return f_min_; }
  const CableVector& fMax() const { return f_max_; }
  const ForceControlOptions& options() const { return opt_; }

 private:
  void commandTorques(const KinematicsData* kin, ForceCommand& out) const noexcept;

  const RobotModel& model_;
  const DriveMap& drives_;
  ForceControlOptions opt_;
  CableVector f_min_, f_max_, f_open_;
  KinematicsData kin_;
  MinimumNormResult td_;
};

}  // namespace cablekit
