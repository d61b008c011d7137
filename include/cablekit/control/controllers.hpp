// The four controllers behind the Controller interface (controller.hpp), for callers that report
// their internals (the field, the tunnel's ellipse, the tension distribution). Real-time update().
#pragma once

#include "cablekit/control/controller.hpp"
#include "cablekit/control/ellipse.hpp"

namespace cablekit {

/// The reference of a goal for the joint and force-PD controllers: the trajectory at the goal's
/// time, the held pose, or a minimum-jerk segment to the target (peak speed `target_speed`).
class GoalReference {
 public:
  /// dof of the robot; target_speed (m/s) sets the duration of a segment to a target.
  explicit GoalReference(int dof, double target_speed = 0.05);
  /// Sets the goal at sample time now, starting a target segment or a hold at `current`.
  void set(const ControllerGoal& goal, double now, const Pose& current) noexcept;
  /// The reference at sample time t. Real-time.
  void evaluate(double t, TrajectoryState& out) noexcept;
  /// The goal.
  const ControllerGoal& goal() const noexcept { return goal_; }

 private:
  ControllerGoal goal_;
  Pose from_, to_;
  double t0_ = 0.0, duration_ = 0.0, speed_;
  int hint_ = 0;
};

/// The moving pulley-blocks a controller uses: fixed, or set by a BlockTracker from the pose
/// every cycle and read back from the block sensors (thesis 3.24; position-mode axes).
class BlockAxes {
 public:
  BlockAxes(const RobotModel& model, const ControllerSpec& spec);
  /// The blocks of this cycle's kinematics; with tracking also the set-points for x (out.block).
  const BlockVector& cycle(const SensorReadings& in, const Pose& x, double dt, DriveCommand& out,
                           long& at_limit) noexcept;
  /// The blocks of the last cycle.
  const BlockVector& blocks() const noexcept { return blocks_; }
  /// The blocks are at s (of the robot's size, else ignored); tracking restarts from there.
  void reset(const BlockVector& s) noexcept;
  bool tracking() const noexcept { return track_; }

 private:
  bool track_;
  BlockTracker tracker_;
  BlockVector blocks_;
};

/// Joint-space position control of the goal's reference (feed-forward + PID per motor), torque
/// or voltage drives.
class JointController final : public Controller {
 public:
  JointController(const RobotModel& model, const DriveMap& drives, const ControllerSpec& spec);
  bool warmStart(const Pose& x, CableVector& f) noexcept override;
  void setGoal(const ControllerGoal& goal, double now) noexcept override;
  ControllerStatus update(const SensorReadings& in, DriveCommand& out) noexcept override;
  void reset() noexcept override { ctl_.reset(); }
  /// Motor-angle error of the last cycle, measured minus set-point (rad): the following error.
  const CableVector& followingError() const noexcept { return error_; }
  const Pose& pose() const noexcept override { return ref_.pose; }
  const Pose& reference() const noexcept override { return ref_.pose; }
  const CableVector& tensions() const noexcept override { return jc_.f_ff; }
  const BlockVector& blocks() const noexcept override { return axes_.blocks(); }
  void setBlocks(const BlockVector& s) noexcept override { axes_.reset(s); }
  /// Largest |PWM duty| commanded (voltage drives).
  double peakDuty() const noexcept { return peak_duty_; }
  /// The last cycle's set-points and torques.
  const JointCommand& command() const noexcept { return jc_; }

 private:
  static JointControlOptions options(const RobotModel& model, const DriveMap& drives,
                                     const ControllerSpec& spec);
  const RobotModel& model_;
  JointPositionController ctl_;
  BlockAxes axes_;
  GoalReference goal_;
  TrajectoryState ref_;
  JointCommand jc_;
  CableVector error_;
  double peak_duty_ = 0.0;
};

/// Shared by the torque-mode force controllers: pose from the encoders (PoseEstimator), the
/// operational force to tensions (ForceController) and torques.
class ForceControllerBase : public Controller {
 public:
  bool warmStart(const Pose& x, CableVector& f) noexcept override;
  void reset() noexcept override {}
  const Pose& pose() const noexcept override { return x_; }
  const CableVector& tensions() const noexcept override { return cmd_.f; }
  const BlockVector& blocks() const noexcept override { return axes_.blocks(); }
  void setBlocks(const BlockVector& s) noexcept override { axes_.reset(s); }
  /// The last cycle's tension distribution.
  const ForceCommand& command() const noexcept { return cmd_; }
  /// The distribution's bounds and options.
  const ForceController& distribution() const noexcept { return force_; }

 protected:
  ForceControllerBase(const RobotModel& model, const DriveMap& drives, const ControllerSpec& spec);
  /// Estimates the pose (kept when not accepted) and, when tracking, sets the block set-points.
  bool estimate(const SensorReadings& in, DriveCommand& out) noexcept;
  /// Tensions and torques for the operational force F at the estimated pose.
  ControllerStatus command(const Wrench& F, const SensorReadings& in, DriveCommand& out) noexcept;

  const RobotModel& model_;
  ForceController force_;
  PoseEstimator estimator_;
  BlockAxes axes_;
  ForceCommand cmd_;
  Pose x_;
};

/// Operational PD toward the goal's reference in torque mode (no D term by default: docs).
class ForcePdController final : public ForceControllerBase {
 public:
  ForcePdController(const RobotModel& model, const DriveMap& drives, const ControllerSpec& spec);
  bool warmStart(const Pose& x, CableVector& f) noexcept override;
  void setGoal(const ControllerGoal& goal, double now) noexcept override;
  ControllerStatus update(const SensorReadings& in, DriveCommand& out) noexcept override;
  const Pose& reference() const noexcept override { return ref_.pose; }
  /// The operational force of the last cycle.
  const Wrench& force() const noexcept { return F_; }

 private:
  static constexpr double kRotational = 1e-2;  // rotations: stiffness x (0.1 m)^2
  GoalReference goal_;
  double alpha_ = 1.0;
  Pose v_, last_;
  Twist e_;
  Wrench F_;
  TrajectoryState ref_;
};

/// Elliptical force tunnel (thesis 5.6.4) toward the goal's target, from where the end-effector
/// is when the goal is set; a Hold goal renders no field (gravity compensation only).
class TunnelController final : public ForceControllerBase {
 public:
  TunnelController(const RobotModel& model, const DriveMap& drives, const ControllerSpec& spec);
  void setGoal(const ControllerGoal& goal, double now) noexcept override;
  ControllerStatus update(const SensorReadings& in, DriveCommand& out) noexcept override;
  const Pose& reference() const noexcept override { return ref_; }
  /// The tunnel (its virtual time, foci and ellipse).
  const EllipticalForceTunnel& tunnel() const noexcept { return tunnel_; }
  /// The field of the last cycle.
  const FieldOutput& field() const noexcept { return field_; }
  /// Where the current task started and where it goes.
  const Vec2& taskStart() const noexcept { return from_; }
  const Vec2& taskTarget() const noexcept { return to_; }
  /// True while a task runs (a Target goal).
  bool active() const noexcept { return active_; }

 private:
  EllipticalForceTunnel tunnel_;
  FieldOutput field_;
  Vec2 from_ = Vec2::Zero(), to_ = Vec2::Zero();
  Pose ref_;
  bool active_ = false, pending_ = false, has_origin_ = false;
};

/// Straight virtual wall (thesis 5.7); the goal is ignored.
class WallController final : public ForceControllerBase {
 public:
  WallController(const RobotModel& model, const DriveMap& drives, const ControllerSpec& spec);
  void setGoal(const ControllerGoal& goal, double now) noexcept override;
  ControllerStatus update(const SensorReadings& in, DriveCommand& out) noexcept override;
  const Pose& reference() const noexcept override { return x_; }
  /// The wall's field of the last cycle (at the estimated pose).
  const FieldOutput& field() const noexcept { return field_; }

 private:
  FieldOutput field_;
};

}  // namespace cablekit
