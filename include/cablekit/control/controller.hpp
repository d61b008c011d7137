// The Controller interface and its four controllers, for the simulator, the runtime and the
// console alike (docs/control.md "Controllers"): joint (feed-forward + PID per motor, torque or
// voltage drives; CUBE^2 Fig. 15b, Ennaiem Fig. 12), force (operational PD in torque mode), tunnel
// (elliptical force tunnel, thesis 5.6.4) and wall (virtual wall, thesis 5.7). A ControllerSpec
// names the type and its options; makeController() builds one. update() is real-time.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "cablekit/control/block_control.hpp"
#include "cablekit/control/drives.hpp"
#include "cablekit/control/force_control.hpp"
#include "cablekit/control/force_field.hpp"
#include "cablekit/control/joint_pid.hpp"
#include "cablekit/control/pose_estimator.hpp"
#include "cablekit/control/wall_experiment.hpp"
#include "cablekit/dynamics/simulator.hpp"
#include "cablekit/model/drive_io.hpp"
#include "cablekit/trajectory/trajectory.hpp"

namespace cablekit {

/// The controllers makeController() builds.
enum class ControllerType { Joint, Force, Tunnel, Wall };
/// Name of a type ("joint", "force", "tunnel", "wall").
const char* toString(ControllerType t);
/// Parses a type name; std::nullopt when unknown.
std::optional<ControllerType> parseControllerType(const std::string& s);

/// What a controller is to do: hold a pose, follow a trajectory, or reach a target point.
struct ControllerGoal {
  enum class Kind { Hold, Trajectory, Target };
  Kind kind = Kind::Hold;
  /// Trajectory: followed from time `start` (s, the sample time it begins at), wrapped into one
  /// cycle of `cycle_time` when > 0 (repeated exercises). Must outlive the goal.
  const Trajectory* trajectory = nullptr;
  double start = 0.0;
  double cycle_time = 0.0;
  Pose target;  ///< Target: the point to reach (pose coordinates; tunnel: x, y).
  Pose origin;  ///< Target: where the way to it starts (empty: where the end-effector is).
  Pose hold;    ///< Hold: the pose to hold (empty: where the controller estimates it is).
};

/// A controller's type and options; defaults are those of `cablekit simulate`.
struct ControllerSpec {
  ControllerType type = ControllerType::Joint;
  double period = 1e-3;  ///< Control period (s).
  // Joint controller.
  FeedForward feed_forward = FeedForward::Dynamic;
  double bandwidth = 25.0;     ///< PID bandwidth (rad/s): kp = I w^2, kd = 2 I w, ki = kp w / 10.
  double torque_limit = 10.0;  ///< PID output limit (N m).
  DriveMode drive = DriveMode::Torque;  ///< Torque, or Voltage (DC gear-motors, CUBE^2).
  DcMotor dc_motor;                     ///< Voltage drives: the motors (bridge supply and drop).
  double current_limit = 2.0;           ///< Voltage drives: current the torque is limited to (A).
  int pwm_bits = 8;                     ///< Voltage drives: PWM resolution (0: continuous).
  /// Drum inertia (kg m^2) used for the gains where the robot file gives none (the simulator's).
  double winch_inertia_if_unknown = 1e-4;
  // Force controllers (force, tunnel, wall).
  ForceControlOptions force;                 ///< Saturation, gravity compensation, tension bounds.
  PoseEstimatorOptions estimator;            ///< period is set from `period`.
  double stiffness = 2000.0;                 ///< Force PD: stiffness toward the reference (N/m).
  double damping = 0.0;                      ///< Force PD: damping (N s/m).
  double velocity_filter = 50.0;             ///< Force PD: cut-off of the velocity estimate (Hz).
  ForceTunnelParameters tunnel;              ///< Tunnel.
  VirtualWall wall = WallExperiment{}.wall;  ///< Wall.
  // Moving pulley-blocks.
  bool track_blocks = false;  ///< The blocks follow the end-effector (thesis 3.24).
  BlockVector blocks;         ///< Fixed blocks, or where tracking starts; empty: home.
  /// Tracking speed limit (m/s or rad/s) below each block's own max_speed; infinite: the blocks'.
  double block_max_speed = std::numeric_limits<double>::infinity();
  /// Empty when valid for the robot, otherwise what is wrong (naming the field).
  std::string validate(const RobotModel& model) const;
};

/// Outcome of one control cycle.
enum class ControllerStatus {
  Ok,         ///< Command computed.
  Saturated,  ///< A limit or saturation scaling shaped the command.
  StalePose,  ///< The pose estimate was not accepted this cycle (the last one is used).
  Fault,      ///< The controller could not compute its command (see counters).
};
/// Readable name of a status.
const char* toString(ControllerStatus s);

/// What a controller counted since it started.
struct ControllerCounters {
  long cycles = 0;
  long saturated = 0;  ///< Joint: output limit hit; force: scaled + clamped + exceeded.
  long scaled = 0, clamped = 0, exceeded = 0;  ///< Force: by kind.
  long stale_pose = 0;                         ///< Force: pose estimates not accepted.
  long block_at_limit = 0;                     ///< Block set-points at a guide end.
  long faults = 0;                             ///< Cycles whose command could not be computed.
  const char* first_fault = "";                ///< The first fault's status name.
};

/// A controller: sensor readings in, drive command out, at the control rate.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Prepares a run at rest at pose x: warm starts, and the tensions f to start with (the
  /// simulator is reset with them); false when x has no set-points. Real-time.
  virtual bool warmStart(const Pose& x, CableVector& f) noexcept = 0;
  /// warmStart() that returns the tensions and throws cablekit::Error when it fails.
  CableVector start(const Pose& x);
  /// Sets what to do from the sample at time `now` on. Real-time.
  virtual void setGoal(const ControllerGoal& goal, double now) noexcept = 0;
  /// One cycle. Real-time.
  virtual ControllerStatus update(const SensorReadings& in, DriveCommand& out) noexcept = 0;
  /// Clears integrators and filters (after a stop); keeps the goal.
  virtual void reset() noexcept = 0;
  /// The pose the controller works with: its estimate (force) or its reference (joint).
  virtual const Pose& pose() const noexcept = 0;
  /// The reference of the last cycle (joint, force: the goal's pose; tunnel: the front focus).
  virtual const Pose& reference() const noexcept = 0;
  /// Tensions the last command asks of the cables (N): feed-forward or distributed.
  virtual const CableVector& tensions() const noexcept = 0;
  /// The blocks of the last cycle's kinematics.
  virtual const BlockVector& blocks() const noexcept = 0;
  /// Where the blocks are (homed frame), for the next warm start; tracking restarts from there.
  /// Real-time.
  virtual void setBlocks(const BlockVector& s) noexcept = 0;
  /// Counters since construction.
  const ControllerCounters& counters() const noexcept { return counters_; }
  /// The spec it was built from.
  const ControllerSpec& spec() const noexcept { return spec_; }

 protected:
  explicit Controller(const ControllerSpec& spec) : spec_(spec) {}
  ControllerSpec spec_;
  ControllerCounters counters_;
};

/// Builds the controller of spec for the robot (the model and drives must outlive it); throws
/// cablekit::Error naming what is wrong.
std::unique_ptr<Controller> makeController(const RobotModel& model, const DriveMap& drives,
                                           const ControllerSpec& spec);

/// Sample time `now` mapped into the goal's trajectory: start time plus the elapsed time, wrapped
/// into one cycle when cycle_time > 0.
double goalTime(const ControllerGoal& g, double now) noexcept;

/// Keeps a drive command within the tension limits: the tension each value asks for (torque mode:
/// G tau / r; voltage mode: that of the duty's steady torque at motor speed `speed`, size 0: at
/// rest) is clamped into [f_min, f_max] and only values outside are rewritten. `sent` receives the
/// tensions the command now asks for. Returns whether a value changed. Real-time.
bool limitTensions(const DriveMap& drives, const DcMotor& dc, const CableVector& f_min,
                   const CableVector& f_max, const CableVector& speed, DriveCommand& cmd,
                   CableVector& sent) noexcept;

}  // namespace cablekit
